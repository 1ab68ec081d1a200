# Seed 004: the high-speed four-bar of a punching machine whose follower is
# the steel plate with holes of this folder (follower.geo, plane-stress
# quadrilaterals), reduced by the pipeline (${body}).  The seed gives no
# dimensions of the mechanism: these are ours.  Ground O2 O4 = 220 mm, crank
# 50 mm, coupler 200 mm (rigid steel bars 20 x 10 mm), follower 200 mm
# between its bores (the plate); a crank-rocker (Grashof), the follower
# swinging between 107 and 138 degrees.  The crank turns at ${rpm} rpm (the
# seed's 5000 rpm by default); 1200 steps per revolution, three revolutions,
# the summary over the third (the start-up transient has died out by then).
title: "seed 004 four-bar, follower plate, ${rpm} rpm"
ground:
  points: {O2: [0, 0], O4: [0.220, 0]}
bodies:
  - name: crank
    type: rigid
    mass: 0.0785               # 7850 * 20e-3 * 10e-3 * 0.050
    com: [0.025, 0]
    inertia: 1.636e-5          # m l^2 / 12
    position: [0, 0]
    angle: 0
    points: {O: [0, 0], A: [0.050, 0]}
  - name: coupler
    type: rigid
    mass: 0.314                # 7850 * 20e-3 * 10e-3 * 0.200
    com: [0.100, 0]
    inertia: 1.0467e-3         # m l^2 / 12
    position: [0.050, 0]
    angle: 1.1318
    points: {A: [0, 0], B: [0.200, 0]}
  - name: follower
    type: flexible
    file: ${body}
    reference: pinned          # frame on the chord of the two bore centres
    nodes: [${node.A}, ${node.B}]
    damping: {ratios: [0.02, 0.02], at_hz: [3000, 12000]}   # 2 % over the kept modes' range
    position: [0.220, 0]
    angle: 2.0098
    points: {O: ${node.A}, B: ${node.B}}
joints:
  - {name: A1, type: revolute, points: [ground.O2, crank.O], angle: 0}
  - {name: B, type: revolute, points: [crank.A, coupler.A]}
  - {name: C, type: revolute, points: [coupler.B, follower.B]}
  - {name: D, type: revolute, points: [ground.O4, follower.O]}
drivers:
  - {joint: A1, rpm: ${rpm}}
analysis:
  type: transient
  t_end: ${= 180 / rpm}        # three revolutions
  step: ${= 60 / rpm / 1200}
  rho_inf: 0.8
outputs:
  every: 1                     # every step: the quasi-static response differentiates q
  window: [${= 120 / rpm}, ${= 180 / rpm}]
  channels: [angle A1, angle D, modal follower, gauge follower.1, reaction C, reaction D, energy]
  plot: [D.angle]              # the follower swinging 107 .. 138 degrees
