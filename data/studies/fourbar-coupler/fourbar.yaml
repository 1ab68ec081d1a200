# Seed 001 (ICIAME 2014): four-bar with a flexible aluminium coupler at
# 308.44 rpm.  Tables 1-2: ground 250, crank 110, coupler 280, rocker 260 mm;
# crank A = 108 mm^2, coupler and rocker A = 40 mm^2, I = 9 mm^4; aluminium
# E = 71 GPa, rho = 2770 kg/m^3.  Crank and rocker are rigid, the coupler is
# the reduced body of the pipeline (pipeline.yaml: Craig-Bampton of coupler.inp).
# The rocker length is the pipeline parameter ${rocker} (a template of
# ../seed001/fourbar.yaml for flexcms run, docs/run.md).
# Measured RMS midspan strain of the coupler: 1.34e-4 (Table 3).
title: "seed 001 four-bar, flexible coupler, 308.44 rpm"
ground:
  points: {O2: [0, 0], O4: [0.250, 0]}
bodies:
  - name: crank
    type: rigid
    mass: 0.03291            # 2770 * 108e-6 * 0.110
    com: [0.055, 0]
    inertia: 3.318e-5        # m l^2 / 12
    position: [0, 0]
    angle: 0
    points: {O: [0, 0], A: [0.110, 0]}
  - name: coupler
    type: flexible
    file: ${body}            # the reduced body of this pipeline
    mesh: ${dir}/../seed001/coupler.inp   # drawn deformed in the animation
    reference: pinned        # frame on the chord of the two joint nodes
    nodes: [1, 21]
    modes: 8                 # the lowest 8 modes of the coupler in its pinned frame
    damping: {modal: [0.02]} # 2 % in every mode: see README.md
    stiffening: off          # like the strip (plane elements have no geometric stiffness);
                             # on, the joint loads stiffen it: docs/dyn-studies.md, seed 001
    position: [0.110, 0]
    angle: 1.173
    points: {A: 1, B: 21}
    gauges:
      # midspan, outer fibre (rectangle with A = 40 mm^2, I = 9 mm^4: h = 1.643 mm)
      - {name: mid, nodes: [11, 12], x1: [0.140, 0], x2: [0.154, 0], xi: 0, y: 0.0008216, E: 71.0e9}
  - name: rocker
    type: rigid
    mass: ${= 2770 * 40e-6 * rocker}   # rho A l
    com: [${= rocker / 2}, 0]
    inertia: ${= 2770 * 40e-6 * rocker^3 / 12}
    position: [0.250, 0]
    angle: 1.692
    points: {O: [0, 0], B: [${rocker}, 0]}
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
  channels: [angle A1, angle D, strain coupler.mid, stress coupler.mid, modal coupler,
             reaction B, position coupler.B, energy]
  plot: [coupler.mid.strain]
  animation: {every: 100}
