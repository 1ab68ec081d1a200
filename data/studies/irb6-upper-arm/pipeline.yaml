# ASEA IRb6 upper arm (seed 002, sections 5.3.1 and 6.1): the thin-walled
# aluminium box meshed by gmsh with 8-node shells, its two joint bearing rings
# tied to joint centre nodes, reduced to a flexible body.
title: "ASEA IRb6 upper arm (seed 002): aluminium box, 8-node shells, bearing rings"
parameters:
  h: 0.02                  # mesh size (m): 0.04 coarse, 0.01 fine
model:
  geometry: arm.geo
  gmsh_dim: 2              # a surface mesh
  set: {h: "${h}"}
  dim: 3                   # shells in space
  sections: ["ARM:shell:E=70e9,nu=0.33,rho=2700,t=0.005"]
assemble: {}
modes:                     # free-free natural frequencies of the full model
  count: 16
reduce:
  # joint centre nodes on the bore axes, tied to the ring nodes of both side
  # walls by RBE3 (the bearing's load spread over the ring without stiffening
  # it; RBE2 would make each ring rigid: first mode with A clamped 244 Hz
  # instead of 173 Hz at h = 0.02)
  joints: ["A=RING_A:rbe3", "B=RING_B:rbe3"]
  interface: [A, B]
  modes: 12                # fixed-interface modes
  args: [--units, "m kg s N"]
compare:                   # joint A clamped in both models (the arm on its elbow)
  fix: [A]
  sweep: [2, 4, 8, 12]
  compare: 8
checks:
  mass:
    value: 3.658142        # 2700 * 0.005 * (0.6 * 2 * (0.095 + 0.135) - 4 pi 0.02^2)
    rtol: 1.0e-4
    what: "rho t (mid-surface area - 4 bores)"
sweep:
  parameter: h
  unit: m
  values: [0.04, 0.02, 0.01]
