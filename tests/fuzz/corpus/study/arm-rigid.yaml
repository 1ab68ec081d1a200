# An ASEA IRb6-like arm (seed 002) from Denavit-Hartenberg rows (section 3.1,
# (3-3)): base rotation about the vertical, shoulder and elbow about
# horizontal axes.  Rigid links with the seed's masses, centres and inertias
# (section 5.3 table: lower arm 7.26 kg, upper arm with wrist and holder
# 10.79 kg); joints flexible near 14 Hz (section 6.3: "most flexibility
# effects are due to elasticity at the joints"), each a torsional spring and
# damper behind its motor; a 6 kg payload at the tool (the maximum load).
# The motors move point to point (a spline through rest positions); the tool
# deviates from the rigid arm at the motor angles by the joint deflections.
# Lengths: lower arm 0.45 m, elbow to wrist 0.5 m (the bundled upper-arm
# box), base height 0.7 m, tool 0.1 m beyond the wrist (the seed gives the
# link data, not these lengths).
title: "IRb6-like arm, rigid links, 14 Hz joints, point-to-point move"
dim: 3
arm:
  #    a     alpha               d    theta0
  dh: [[0,    1.5707963267948966, 0.7, 0],
       [0.45, 0,                  0,   1.4],
       [0.5,  0,                  0,   -1.6]]
  joints: [base, shoulder, elbow]
  tool: [0.1, 0, 0]
  links:
    - {name: column, mass: 40, com: [0, -0.3, 0], inertia: [1.2, 0.4, 1.2]}
    - {name: lower, mass: 7.26, com: [-0.245, 0.01, 0.005], inertia: [0.0598, 0.306, 0.306]}
    - {name: upper, mass: 10.79, com: [-0.212, 0, 0], inertia: [0.0313, 1.12, 1.12]}
payload: [{point: upper.tool, mass: 6.0}]
gravity: [0, 0, -9.81]
drivers:
  # motor angles (rad) at rest, moving between 0.2 s and 1.0 s; the joint
  # springs give the arm locked at its motors 13.5, 14.1 and 32.5 Hz with
  # 4-9 % damping in the start pose (flexcms linearize)
  - {joint: base, table: [[0, 0], [0.2, 0], [1.0, 0.8], [1.5, 0.8]],
     stiffness: 4.4e4, damping: 50}
  - {joint: shoulder, table: [[0, 1.4], [0.2, 1.4], [1.0, 1.0], [1.5, 1.0]],
     stiffness: 1.0e5, damping: 90}
  - {joint: elbow, table: [[0, -1.6], [0.2, -1.6], [1.0, -1.0], [1.5, -1.0]],
     stiffness: 5.0e4, damping: 45}
# start: static: from the static equilibrium (the joints deflected by
# gravity: the tool 1.29 mm below the rigid arm), not the undeflected pose
analysis: {t_end: 1.5, step: 1.0e-3, rho_inf: 0.8, start: static}
outputs:
  window: [0.2, 1.5]
  channels: [deviation upper.tool, position upper.tool, torque base, torque shoulder,
             torque elbow, angle shoulder, motor shoulder, angle elbow, motor elbow,
             reaction shoulder]
  plot: [upper.tool.dev]
