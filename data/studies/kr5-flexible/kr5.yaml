# The KUKA KR5 sixx R650 (Debian dart-doc's URDF) moving point to point
# with a 5 kg payload, its bicep and forearm flexible: cast-aluminium
# bodies made by `flexcms link` from the links' own STL (tet10, the bores
# tied to the joint nodes, the density scaled to the URDF masses), against
# kr5-rigid.yaml, the same robot with rigid links.  run.sh makes the bodies
# (links/link=bicep/body.h5, links/link=forearm/body.h5 beside a copy of
# this file, by pipeline.yaml) and runs both studies and flexcms linearize;
# docs/urdf.md has the figures.
title: "KUKA KR5, flexible bicep and forearm, point-to-point move"
dim: 3
robot:
  urdf: "/usr/share/doc/dart/data/urdf/KR5/KR5 sixx R650.urdf"
  pose: {shoulder_yaw: 0, shoulder_pitch: -0.3, elbow_pitch: 0.6, elbow_roll: 0,
         wrist_pitch: 0.4, wrist_roll: 0}
  tool: {link: palm, offset: [0.05, 0, 0]}
  flexible:
    bicep: {file: links/link=bicep/body.h5, modes: 8, damping: {modal: [0.02]}}
    forearm: {file: links/link=forearm/body.h5, modes: 8, damping: {modal: [0.02]}}
payload: [{point: palm.tool, mass: 5.0}]
# the URDF stands the robot on the world y axis (its base turned -1.57 about x)
gravity: [0, -9.81, 0]
drivers:
  # every joint from rest to rest in 0.4 s (cubic spline through the table)
  - {joint: shoulder_yaw, table: [[0, 0], [0.1, 0], [0.5, 1.2], [0.8, 1.2]]}
  - {joint: shoulder_pitch, table: [[0, -0.3], [0.1, -0.3], [0.5, 0.4], [0.8, 0.4]]}
  - {joint: elbow_pitch, table: [[0, 0.6], [0.1, 0.6], [0.5, -0.4], [0.8, -0.4]]}
  - {joint: elbow_roll, motion: "0"}
  - {joint: wrist_pitch, table: [[0, 0.4], [0.1, 0.4], [0.5, 1.0], [0.8, 1.0]]}
  - {joint: wrist_roll, motion: "0"}
analysis: {t_end: 0.8, step: 5.0e-4, rho_inf: 0.8, start: static}
outputs:
  channels: [deviation palm.tool, position palm.tool, torque shoulder_yaw,
             torque shoulder_pitch, torque elbow_pitch, torque wrist_pitch, modal bicep,
             modal forearm]
  plot: [palm.tool.dev]
