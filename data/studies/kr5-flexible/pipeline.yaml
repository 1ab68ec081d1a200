# One KR5 link made flexible from its own STL and put in the robot:
# URDF -> link (flexcms link --deck-only: gmsh tet10, bores tied to the
# joint nodes, density scaled to the URDF mass) -> reduce (Craig-Bampton,
# the joint nodes JOINTS the interface) -> the point-to-point move of
# kr5-one.yaml with that link flexible, for the bicep and the forearm.
# run.sh runs it and then kr5.yaml (both links flexible) and the rigid robot.
title: "KUKA KR5, flexible ${link} from its STL"
parameters:
  link: bicep
  size: 0.03
model:
  link:
    urdf: "/usr/share/doc/dart/data/urdf/KR5/KR5 sixx R650.urdf"
    link: "${link}"
    size: ${size}
reduce:
  interface: [JOINTS]
  modes: 10
simulate:
  study: kr5-one.yaml
sweep:
  parameter: link
  values: [bicep, forearm]
