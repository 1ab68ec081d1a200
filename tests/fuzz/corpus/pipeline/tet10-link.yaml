# A solid steel link meshed with quadratic tetrahedra (tet10) from a gmsh
# geometry, its bores tied to joint centre nodes, reduced to a flexible body.
title: "solid link: tet10 mesh, bores tied to joint nodes"
parameters:
  h: 0.008                 # mesh size (m)
model:
  geometry: link.geo
  gmsh_dim: 3
  set: {h: "${h}"}
  sections: ["LINK:solid:E=210e9,nu=0.3,rho=7850"]
assemble: {}
modes:                     # free-free natural frequencies of the full model
  count: 16
reduce:
  joints: ["A=BORE_A:rbe2", "B=BORE_B:rbe2"]
  interface: [A, B]
  modes: 8
  args: [--units, "m kg s N"]
compare:                   # joint A clamped in both models
  fix: [A]
  sweep: [2, 4, 8]
  compare: 6
checks:
  mass:
    value: 1.785354        # 7850 * (0.3 * 0.04 * 0.02 - 2 pi 0.01^2 * 0.02)
    rtol: 1.0e-4
    what: "rho (L B T - 2 pi r^2 T)"
  frequencies:             # free-free Euler-Bernoulli bar of the solid section
    - {mode: 7, hz: 1181.5, what: "bending across T, (4.730^2 / 2 pi L^2) sqrt(E B T^3/12 / rho B T), no bores"}
    - {mode: 8, hz: 2362.9, what: "bending across B, same formula, no bores (shear lowers it)"}
