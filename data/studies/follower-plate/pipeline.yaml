# Seed 004: the follower link of a high-speed punching four-bar, a steel
# plate with holes meshed with linear plane-stress quadrilaterals, reduced to
# a planar flexible body with its bores tied to joint centre nodes.
title: "seed 004 follower plate: plane-stress quadrilaterals"
parameters:
  h: 0.004                 # mesh size (m)
  rpm: 5000                # crank speed (the seed's)
model:
  geometry: follower.geo
  gmsh_dim: 2
  set: {h: "${h}"}
  dim: 2                   # planar: UX UY (RZ at the joint nodes)
  sections: ["PLATE:plane-stress:E=210e9,nu=0.3,rho=7850,t=0.01"]
assemble: {}
modes:                     # free-free natural frequencies of the full model
  count: 16
reduce:
  joints: ["A=BORE_A:rbe2", "B=BORE_B:rbe2"]
  interface: [A, B]
  modes: 8
  gauges:                  # strain and stress rows in the body (the element nearest each point)
    - {name: edge, at: [0.1, 0.028]}       # top edge over the middle hole
    - {name: hole, at: [0.1, 0.0115]}      # top of the middle hole
    - {name: hole70, at: [0.14, 0.0115]}   # top of the hole at 0.7 L
    - {name: root, at: [0.03, 0.027]}      # top edge by bore A
  args: [--units, "m kg s N"]
compare:                   # joint A clamped in both models
  fix: [A]
  sweep: [2, 4, 8]
  compare: 6
checks:
  mass:
    value: 1.018944        # 7850 * 0.01 * (2 R L + pi R^2 - 2 pi RB^2 - 3 pi RH^2)
    rtol: 5.0e-3           # linear quads cut the circles by chords (O(h^2))
    what: "rho t (stadium - bores - holes)"
simulate:
  study: fourbar.yaml
stress:                    # stress at the gauges over the simulation
  body: follower
  against: A1.angle
  quasi_static: {parameter: rpm, value: 100}   # the same mechanism at 100 rpm, scaled by (rpm / 100)^2
sweep:                     # the crank speed: where does the vibration matter?
  parameter: rpm
  unit: rpm
  values: [2500, 5000, 10000, 15000, 20000]
  plot: [edge.stress_xx, hole70.stress_xx]
