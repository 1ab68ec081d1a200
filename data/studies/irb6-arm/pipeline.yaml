# The IRb6-like arm with the seed 002 upper arm flexible: the aluminium box
# of data/studies/irb6-upper-arm (gmsh, 8-node shells, bearing rings tied
# to joint nodes A and B by RBE3, as in seed 002), reduced by Craig-Bampton, then driven in
# the three-link arm of arm.yaml (DH rows, 14 Hz joints, point-to-point
# motors, 6 kg payload): tool deviation from the rigid arm, the box's
# elastic deflection at the wrist joint, its modal coordinates, joint
# torques.  The rigid-link arm is arm-rigid.yaml (flexcms simulate).
title: "IRb6-like arm (seed 002): flexible upper arm box in a three-link arm"
parameters:
  h: 0.02                  # mesh size (m)
  modes: 8                 # elastic modes of the upper arm kept in the arm
model:
  geometry: ../irb6-upper-arm/arm.geo
  gmsh_dim: 2
  set: {h: "${h}"}
  dim: 3
  sections: ["ARM:shell:E=70e9,nu=0.33,rho=2700,t=0.005"]
reduce:
  joints: ["A=RING_A:rbe3", "B=RING_B:rbe3"]
  interface: [A, B]
  modes: 12
  # a strain gauge on the box's top wall near the elbow, mid-surface (the
  # element nearest the point; element 116 of the h = 0.02 mesh): the
  # bending strain, channel 'gauge upper.1' of the study
  gauges: [{name: elbow, at: [0.124, 0.0675, 0]}]
  args: [--units, "m kg s N"]
simulate:
  study: arm.yaml
checks:
  mass:
    value: 3.658142        # 2700 * 0.005 * (0.6 * 2 * (0.095 + 0.135) - 4 pi 0.02^2)
    rtol: 1.0e-4
    what: "rho t (mid-surface area - 4 bores)"
