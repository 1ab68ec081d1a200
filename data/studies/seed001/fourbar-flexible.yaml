# Seed 001 (ICIAME 2014) with all three links flexible (issue 20: it says
# the rig's crank, coupler and rocker all have the coupler's section, A =
# 40 mm^2, I = 9 mm^4, aluminium; the seed's Table 2 gives the crank 108
# mm^2): crank.inp and rocker.inp are the coupler's beams at 110 and 260 mm
# (10 and 20 B21), reduced as coupler.h5 is (data/README.md).  Every link
# is pinned at its two joints, 8 modes, 2 % modal damping; the motor drives
# the crank's root.  So slender a crank puts the mechanism's first mode at
# 21.0 Hz, on the 4th crank harmonic (20.6 Hz): the RMS midspan strain is
# 7.77e-4, 5.8 times the measured 1.34e-4 (Table 3), so the rig's crank is
# stiffer.  With the crank rigid and the rocker flexible it is 1.020e-4, as
# with the coupler alone.  docs/dyn-studies.md, "Seed 001", has the table
# and what explains the gap (and what does not).
title: "seed 001 four-bar, all three links flexible, 308.44 rpm"
ground:
  points: {O2: [0, 0], O4: [0.250, 0]}
bodies:
  - name: crank
    type: flexible
    file: crank.h5
    reference: pinned
    nodes: [1, 11]
    modes: 8
    damping: {modal: [0.02]}
    stiffening: off          # linear, as fourbar.yaml (coupler.h5 has none)
    position: [0, 0]
    angle: 0
    points: {O: 1, A: 11}
  - name: coupler
    type: flexible
    file: coupler.h5
    mesh: coupler.inp
    reference: pinned
    nodes: [1, 21]
    modes: 8
    damping: {modal: [0.02]}
    stiffening: off          # linear, as fourbar.yaml (coupler.h5 has none)
    position: [0.110, 0]
    angle: 1.172601426      # closes the loop exactly: a rounded angle strains the links
    points: {A: 1, B: 21}
    gauges:
      # midspan, outer fibre (rectangle with A = 40 mm^2, I = 9 mm^4: h = 1.643 mm)
      - {name: mid, nodes: [11, 12], x1: [0.140, 0], x2: [0.154, 0], xi: 0, y: 0.0008216, E: 71.0e9}
  - name: rocker
    type: flexible
    file: rocker.h5
    reference: pinned
    nodes: [1, 21]
    modes: 8
    damping: {modal: [0.02]}
    stiffening: off          # linear, as fourbar.yaml (coupler.h5 has none)
    position: [0.250, 0]
    angle: 1.691971776
    points: {O: 1, B: 21}
joints:
  - {name: A1, type: revolute, points: [ground.O2, crank.O], angle: 0}
  - {name: B, type: revolute, points: [crank.A, coupler.A]}
  - {name: C, type: revolute, points: [coupler.B, rocker.B]}
  - {name: D, type: revolute, points: [ground.O4, rocker.O]}
drivers:
  - {joint: A1, rpm: 308.44}
analysis:
  type: transient
  t_end: 1.5
  step: 1.0e-4
  rho_inf: 0.8
outputs:
  every: 5
  window: [1.1107, 1.5]      # two crank revolutions in steady state
  channels: [angle A1, angle D, strain coupler.mid, modal coupler, reaction B, energy]
  plot: [coupler.mid.strain]
