# The IRb6-like arm of arm-rigid.yaml with a flexible upper arm: the seed
# 002 aluminium box (data/studies/irb6-upper-arm: 8-node shells, bearing
# rings tied to joint nodes A and B, Craig-Bampton) clamped at its elbow
# node A, with the rigid wrist and holder (3.12 kg, seed 002 section 5.3)
# held at node B by wrist joint J4 (prescribed at rest) and a 6 kg payload at
# the tool.  flexcms run data/studies/irb6-arm/pipeline.yaml makes the body
# (with a strain gauge near the elbow, gauge upper.1) and runs this study
# with ${body} and ${node.A}, ${node.B}, the ids of the joint centre nodes it
# made (they change with the mesh size; flexcms info BODY.h5 lists them: A
# at x = 0.05, B at 0.55).
title: "IRb6-like arm, flexible upper arm, 14 Hz joints, point-to-point move"
dim: 3
arm:
  #    a     alpha               d    theta0
  dh: [[0,    1.5707963267948966, 0.7, 0],
       [0.45, 0,                  0,   1.4],
       [0.5,  0,                  0,   -1.6],
       [0.1,  0,                  0,   0]]
  joints: [base, shoulder, elbow, wrist]
  tool: [0, 0, 0]
  links:
    - {name: column, mass: 40, com: [0, -0.3, 0], inertia: [1.2, 0.4, 1.2]}
    - {name: lower, mass: 7.26, com: [-0.245, 0.01, 0.005], inertia: [0.0598, 0.306, 0.306]}
    # the box in its mesh coordinates: x along the arm, the bores along z;
    # DH frame 3 is at node B (x = 0.55)
    - {name: upper, type: flexible, file: "${body}", reference: clamped, nodes: [${node.A}],
       modes: ${modes}, damping: {modal: [0.02]}, dh_origin: [0.55, 0, 0],
       points: {j3: ${node.A}, j4: ${node.B}}}
    - {name: wrist, mass: 3.12, com: [-0.1043, 0, 0], inertia: [0.0036, 0.0056, 0.0059]}
payload: [{point: wrist.tool, mass: 6.0}]
gravity: [0, 0, -9.81]
drivers:
  # arm-rigid.yaml's motors and joint springs: here (a lighter upper arm)
  # 15.0, 15.3 and 35.9 Hz, the box's first mode in the arm 252 Hz
  # (flexcms linearize, start pose, 8 modes)
  - {joint: base, table: [[0, 0], [0.2, 0], [1.0, 0.8], [1.5, 0.8]],
     stiffness: 4.4e4, damping: 50}
  - {joint: shoulder, table: [[0, 1.4], [0.2, 1.4], [1.0, 1.0], [1.5, 1.0]],
     stiffness: 1.0e5, damping: 90}
  - {joint: elbow, table: [[0, -1.6], [0.2, -1.6], [1.0, -1.0], [1.5, -1.0]],
     stiffness: 5.0e4, damping: 45}
  - {joint: wrist, motion: "0"}
# from the static equilibrium: joints and box deflected by gravity
analysis: {t_end: 1.5, step: 5.0e-4, rho_inf: 0.8, start: static}
outputs:
  window: [0.2, 1.5]
  channels: [deviation wrist.tool, elastic upper.j4, gauge upper.1, position wrist.tool,
             modal upper, torque base,
             torque shoulder, torque elbow, torque wrist, angle shoulder, motor shoulder,
             reaction elbow]
  plot: [wrist.tool.dev]
