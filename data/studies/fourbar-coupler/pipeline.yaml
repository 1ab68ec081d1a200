# Seed 001 (ICIAME 2014): the four-bar with a flexible aluminium coupler at
# 308.44 rpm, from the coupler's beam mesh to its reduced body to the
# mechanism: RMS midspan strain of the coupler against the measured 1.34e-4
# (Table 3), and the rocker-length sweep 240-280 mm of the seed's Fig. 6.
title: "seed 001 four-bar, flexible coupler at 308.44 rpm (measured RMS midspan strain 1.34e-4 at rocker 260 mm, Table 3): rocker-length sweep"
parameters:
  rocker: 0.260            # m (Table 1)
model:
  mesh: ../seed001/coupler.inp     # 20 B21 beams, 280 mm, A 40 mm^2, I 9 mm^4
assemble: {}
reduce:
  interface: [A, B]        # the two joints
  modes: 10                # fixed-interface modes (Craig-Bampton)
  recover: all             # rows of T for the strain gauge
  args: [--units, "m kg s N"]
compare:                   # free-free coupler: full against reduced
  sweep: [2, 4, 6, 8, 10]
  compare: 8
simulate:
  study: fourbar.yaml      # the mechanism; ${body} is this pipeline's body
checks:
  mass: {value: 0.031024, rtol: 1.0e-12, what: "rho A L = 2770 * 40e-6 * 0.28"}
  frequencies:
    - {mode: 4, hz: 109.08, what: "free-free Euler-Bernoulli beam, (4.730^2 / 2 pi L^2) sqrt(E I / rho A)"}
  channels:                # RMS midspan strain at rocker 260 mm (seed 001, Table 3)
    - {name: coupler.mid.strain, rms: 1.34e-4, what: "measured (seed 001, Table 3, rocker 260 mm): the gap to this steady state is not explained (docs/dyn-studies.md)"}
    - {name: coupler.mid.strain, rms: 1.38e-4, what: "ANSYS, 2D quads, large deflection, over its first 0.2 s: the start-up transient, not the steady state of this window (seed 001, Table 3; docs/dyn-studies.md)"}
sweep:
  parameter: rocker
  unit: m
  values: [0.240, 0.250, 0.260, 0.270, 0.280]
  plot: [coupler.mid.strain]
