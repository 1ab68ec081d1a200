# Seed 001 (ICIAME 2014): the four-bar with a flexible aluminium coupler at
# 308.44 rpm, from the coupler's beam mesh to its reduced body to the
# mechanism: RMS midspan strain of the coupler against the measured 1.34e-4
# (Table 3), and the rocker-length sweep 240-280 mm of the seed's Fig. 6.
title: "seed 001 four-bar: flexible coupler, rocker-length sweep"
parameters:
  rocker: 0.260            # m (Table 1)
model:
  mesh: ../seed001/coupler.inp     # 20 B21 beams, 280 mm, A 40 mm^2, I 9 mm^4
assemble: {}
reduce:
  interface: [A, B, INNER]
  modes: 0
  recover: all
  args: [--units, "m kg s N"]
simulate:
  study: fourbar.yaml      # the mechanism; ${body} is this pipeline's body
sweep:
  parameter: rocker
  values: [0.240, 0.250, 0.260, 0.270, 0.280]
  plot: [coupler.mid.strain]
