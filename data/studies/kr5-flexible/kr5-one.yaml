# kr5.yaml with one link flexible, ${link}, its body ${body} from the
# pipeline (pipeline.yaml: flexcms link, reduce, this study).
title: "KUKA KR5, flexible ${link}, point-to-point move"
dim: 3
robot:
  urdf: "/usr/share/doc/dart/data/urdf/KR5/KR5 sixx R650.urdf"
  pose: {shoulder_yaw: 0, shoulder_pitch: -0.3, elbow_pitch: 0.6, elbow_roll: 0,
         wrist_pitch: 0.4, wrist_roll: 0}
  tool: {link: palm, offset: [0.05, 0, 0]}
  flexible:
    ${link}: {file: "${body}", modes: 8, damping: {modal: [0.02]}}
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
             torque shoulder_pitch, torque elbow_pitch, torque wrist_pitch, modal ${link}]
  plot: [palm.tool.dev]
