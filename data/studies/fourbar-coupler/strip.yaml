# Seed 001 (ICIAME 2014): the four-bar with a flexible aluminium coupler at
# 308.44 rpm, the coupler a plane-stress strip of 141 x 2 quadrilaterals
# (../seed001/strip.inp, written by strip.py: the same 280 x 1.643 mm
# rectangle as the beam of pipeline.yaml, 24.34 mm thick), its end edges tied
# to joint centre nodes: RMS midspan strain of the coupler at the outer
# fibre against the beam variant and the measured 1.34e-4 (Table 3), and the
# rocker-length sweep 240-280 mm.
title: "seed 001 four-bar, plane-stress strip coupler at 308.44 rpm (measured RMS midspan strain 1.34e-4 at rocker 260 mm, Table 3): rocker-length sweep"
parameters:
  rocker: 0.260            # m (Table 1)
model:
  mesh: ../seed001/strip.inp       # 141 x 2 CPS4I, 280 x 1.643 mm, 24.34 mm thick
assemble: {}
reduce:
  joints: ["A=END_A:rbe2", "B=END_B:rbe2"]   # the end edges on joint centre nodes
  interface: [A, B]        # the two joints
  modes: 10                # fixed-interface modes (Craig-Bampton)
  recover: all             # rows of T for the animation's deformed mesh
  # the midspan gauge: the upper edge (outer fibre) of the element of the top
  # row whose centre is at midspan
  gauges: [{name: mid, at: [0.140, 0.0004], xi: [0, 1, 0]}]
  args: [--units, "m kg s N"]
compare:                   # free-free coupler: full against reduced
  sweep: [2, 4, 6, 8, 10]
  compare: 8
simulate:
  study: fourbar-strip.yaml   # the mechanism; ${body} is this pipeline's body
stress:                    # strain at the gauge over the simulation
  body: coupler
  against: A1.angle
checks:
  mass: {value: 0.031024, rtol: 1.0e-9, what: "rho A L = 2770 * 40e-6 * 0.28"}
  frequencies:
    - {mode: 4, hz: 109.08, what: "free-free Euler-Bernoulli beam, (4.730^2 / 2 pi L^2) sqrt(E I / rho A)"}
  channels:                # RMS midspan strain at rocker 260 mm (seed 001, Table 3)
    - {name: mid.strain_xx, rms: 1.34e-4, what: "measured (seed 001, Table 3, rocker 260 mm): the gap to this steady state is not explained (docs/dyn-studies.md)"}
    - {name: mid.strain_xx, rms: 1.38e-4, what: "ANSYS, 2D quads, large deflection, over its first 0.2 s: the start-up transient, not the steady state of this window (seed 001, Table 3; docs/dyn-studies.md)"}
sweep:
  parameter: rocker
  unit: m
  values: [0.240, 0.250, 0.260, 0.270, 0.280]
  plot: [mid.strain_xx]
