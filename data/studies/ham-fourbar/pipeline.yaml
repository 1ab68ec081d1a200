# Seed 000 (Ham 1991): the four-bar driven by a torque from rest, with a
# flexible steel coupler (a round rod of A = 1e-4 m^2: first bending mode a
# few Hz) against the same coupler made 1000 times stiffer (the rigid limit).
title: "seed 000 Ham's four-bar: flexible against (nearly) rigid coupler"
parameters:
  scale: 1                 # Young's modulus factor of the coupler
model:
  geometry: coupler.geo
  gmsh_dim: 1
  dim: 2
  # A = 1e-4 m^2, round: I = A^2 / (4 pi) = 7.958e-10 m^4
  sections: ["COUPLER:beam:E=${= 2.1e11 * scale},nu=0.3,rho=7800,A=1e-4,Iy=7.958e-10,Iz=7.958e-10,J=1.5916e-9"]
assemble: {}
modes:
  count: 6
reduce:
  interface: [A, B]
  modes: 0
  recover: all
  args: [--units, "m kg s N"]
simulate:
  study: fourbar.yaml
sweep:
  parameter: scale
  unit: "-"
  values: [1, 1000]
  plot: [A1.angle, crank.A.x]
checks:
  frequencies:             # free-free Euler-Bernoulli rod: (4.73004^2 / 2 pi L^2) sqrt(E I / rho A)
    - {mode: 4, hz: 13.0303, what: "free-free Euler-Bernoulli beam, first bending"}
