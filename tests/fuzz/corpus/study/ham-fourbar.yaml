# Seed 000 (Ham 1991): crank 1 m, coupler 2 m, rocker 2.5 m, ground 3 m,
# steel (rho 7800 kg/m^3), A = 1e-4 m^2, input torque 5 + 2 sin(A1) N m,
# A1(0) = 1.1 rad, at rest; no gravity.  Crank and rocker rigid bars
# (m = rho A l, J = m l^2 / 12); the coupler is this pipeline's reduced body.
# The seed's rigid model turns the crank once in about 1.8 s and the
# flexible one slightly slower.
title: "seed 000 Ham's four-bar, flexible coupler (E x ${scale})"
ground:
  points: {O2: [0, 0], O4: [3.0, 0]}
bodies:
  - name: crank
    type: rigid
    mass: 0.78
    com: [0.5, 0]
    inertia: 0.065
    position: [0, 0]
    angle: 1.1
    points: {O: [0, 0], A: [1.0, 0]}
  - name: coupler
    type: flexible
    file: ${body}
    reference: pinned
    nodes: [1, 2]
    modes: all               # Guyan: 3 elastic coordinates after the pinned frame
    position: [0.45360, 0.89121]
    angle: 0.74941
    points: {A: 1, B: 2}
  - name: rocker
    type: rigid
    mass: 1.95
    com: [1.25, 0]
    inertia: 1.015625
    position: [3.0, 0]
    angle: 2.01849
    points: {O: [0, 0], B: [2.5, 0]}
joints:
  - {name: A1, type: revolute, points: [ground.O2, crank.O], angle: 1.1}
  - {name: B, type: revolute, points: [crank.A, coupler.A]}
  - {name: C, type: revolute, points: [coupler.B, rocker.B]}
  - {name: D, type: revolute, points: [ground.O4, rocker.O]}
drivers:
  - {joint: A1, torque: "5 + 2*sin(A1)"}
analysis:
  type: transient
  t_end: 1.85
  step: 1.0e-3
  rho_inf: 0.9
outputs:
  every: 5
  window: [0, 1.85]
  channels: [angle A1, rate A1, position crank.A, modal coupler, energy]
  plot: [A1.angle]
