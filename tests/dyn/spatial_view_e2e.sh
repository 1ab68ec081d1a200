#!/bin/sh
# A spatial flexible body seen deforming: a steel cantilever of 10 B33
# beams (1 m, 20 x 20 mm) reduced with its tip as an interface node, posed
# turned in space (axis (1, 2, 3), 0.7 rad), clamped to ground by a fixed
# joint and loaded at the tip by a fixed global force; the static start
# solves K q = Q.  The animation's first frame (the deformed mesh) against
# the closed form of Euler-Bernoulli statics, node by node: in the body
# frame u_x = P_x x / EA, u_y = P_y x^2 (3 L - x) / (6 EI) (and u_z), placed
# by the pose; the beam gauge on an oblique fibre against N/EA - M c / EI;
# the elastic channel of the tip against u in the body frame, and of a
# point at node 7 (x = 0.6), not an interface node: from the rows of T
# that reduce --recover stored, placed at the body file's coordinates of
# the node; it cannot carry a joint or a force.
# The tip is an interface node, so the constraint modes hold the exact
# static answer and only round-off is left (tolerance 1e-9 of the
# deflection).  Usage: spatial_view_e2e.sh FLEXCMS
FX=$1
. "$(dirname "$0")/../e2e/lib.sh"

{
    echo "*NODE"
    awk 'BEGIN { for (i = 0; i <= 10; i++) printf "%d, %.17g, 0, 0\n", i + 1, i / 10 }'
    echo "*ELEMENT, TYPE=B33, ELSET=BEAM"
    awk 'BEGIN { for (i = 1; i <= 10; i++) printf "%d, %d, %d\n", i, i, i + 1 }'
    printf '*NSET, NSET=A\n1\n*NSET, NSET=B\n11\n'
    printf '*MATERIAL, NAME=STEEL\n*ELASTIC\n2.1e11, 0.3\n*DENSITY\n7850\n'
    printf '*BEAM SECTION, ELSET=BEAM, MATERIAL=STEEL, SECTION=RECT\n0.02, 0.02\n'
} >"$tmp/beam.inp"
cat >"$tmp/arm.yaml" <<'YAML'
title: "spatial cantilever, static tip load"
dim: 3
ground:
  points: {O: [0.1, 0.2, 0.3]}
bodies:
  - name: beam
    type: flexible
    file: beam.h5
    reference: clamped
    nodes: [1]
    modes: all
    stiffening: off          # linear statics: the tip load's axial part would stiffen it
    position: [0.1, 0.2, 0.3]
    rotation: {axis: [1, 2, 3], angle: 0.7}
    points: {A: 1, tip: 11, mid: 7}
    mesh: beam.inp
    gauges:
      - {name: g, nodes: [3, 4], x1: [0.2, 0, 0], x2: [0.3, 0, 0], xi: 0.5,
         offset: [0, 0.006, 0.008], E: 2.1e11}
joints:
  - {name: clamp, type: fixed, points: [ground.O, beam.A]}
forces:
  - {point: beam.tip, fx: "300", fy: "-40", fz: "25"}
analysis: {t_end: 0.001, step: 0.001, start: static}
outputs:
  channels: [strain beam.g, elastic beam.tip, elastic beam.mid, position beam.mid]
  animation: {every: 1}
YAML
status 0 "$FX" reduce -q "$tmp/beam.inp" -i A,B -n 4 --recover all -o "$tmp/beam.h5"
status 0 "$FX" simulate -q --json "$tmp/arm.yaml" -o "$tmp/sim"
cp "$tmp/out" "$tmp/sim.json"
/usr/bin/python3 - "$tmp/sim/frames/frame_00000.vtu" "$tmp/sim.json" <<'PY' || fails=$((fails + 1))
import json, math, re, sys
L, E, a, n = 1.0, 2.1e11, 0.02, 10
EA, EI = E * a * a, E * a ** 4 / 12
R = [0.1, 0.2, 0.3]
ax = [1.0, 2.0, 3.0]
na = math.sqrt(sum(c * c for c in ax))
k = [c / na for c in ax]
th = 0.7
c, s = math.cos(th), math.sin(th)
# Rodrigues: A = c I + s [k]x + (1 - c) k k'
K = [[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]]
A = [[c * (i == j) + s * K[i][j] + (1 - c) * k[i] * k[j] for j in range(3)] for i in range(3)]
f = [300.0, -40.0, 25.0]
fb = [sum(A[i][j] * f[i] for i in range(3)) for j in range(3)]     # A' f
def u_body(x):
    b = x * x * (3 * L - x) / (6 * EI)
    return [fb[0] * x / EA, fb[1] * b, fb[2] * b]
text = open(sys.argv[1]).read()
def array(name):
    m = re.search(r'<DataArray[^>]*%s[^>]*>(.*?)</DataArray>' % name, text, re.S)
    return [float(v) for v in m.group(1).split()]
pts = array('NumberOfComponents="3"')
ids = [int(v) for v in array('Name="node_id"')]
nn = len(ids)
assert nn == 4 + n + 1, nn          # ground O, beam A, tip, mid, then the mesh
scale = max(abs(v) for v in u_body(L))
worst = 0.0
for i in range(4, nn):
    x = (ids[i] - 5) * L / n        # mesh node id j at x = (j - 1) L / n
    p = [x + d for d, x in zip(u_body(x), [x, 0.0, 0.0])]
    want = [R[r] + sum(A[r][q] * p[q] for q in range(3)) for r in range(3)]
    got = pts[3 * i:3 * i + 3]
    worst = max(worst, max(abs(g - w) for g, w in zip(got, want)))
print("deformed mesh: worst node error %.3g m, tip deflection %.4g m" % (worst, scale))
assert worst < 1e-9 * scale, worst
# the gauge: element 3-4 at s = 0.25, fibre offset (0, 0.006, 0.008)
sg = 0.25
o = [0.006, 0.008]
want = fb[0] / EA - (o[0] * fb[1] + o[1] * fb[2]) * (L - sg) / EI
j = json.load(open(sys.argv[2]))
got = [ch["mean"] for ch in j["channels"] if ch["name"] == "beam.g.strain"][0]
print("gauge strain %.10g, closed form %.10g" % (got, want))
assert abs(got - want) < 1e-9 * abs(want), (got, want)
# the elastic channel: the tip's displacement in the body's moving frame
# (docs/study-file.md), not its global components A u
ub = u_body(L)
for c, w in zip("xyz", ub):
    got = [ch["mean"] for ch in j["channels"] if ch["name"] == "beam.tip.u" + c][0]
    print("elastic tip u%s %.10g, body-frame closed form %.10g" % (c, got, w))
    assert abs(got - w) < 1e-9 * scale, (c, got, w)
# the point at recovery node 7: elastic in the body frame, position placed
xm = 0.6
um = u_body(xm)
pm = [xm + um[0], um[1], um[2]]
for c, w, wp in zip("xyz", um, [R[r] + sum(A[r][q] * pm[q] for q in range(3)) for r in range(3)]):
    got = [ch["mean"] for ch in j["channels"] if ch["name"] == "beam.mid.u" + c][0]
    gp = [ch["mean"] for ch in j["channels"] if ch["name"] == "beam.mid." + c][0]
    print("recovery node 7: u%s %.10g (closed form %.10g), %s %.10g (%.10g)" % (c, got, w, c, gp, wp))
    assert abs(got - w) < 1e-9 * scale, (c, got, w)
    assert abs(gp - wp) < 1e-9 * scale, (c, gp, wp)
PY
# a load at a recovery node is refused, naming the point and the node
sed 's/point: beam.tip/point: beam.mid/' "$tmp/arm.yaml" >"$tmp/arm_bad.yaml"
status 1 "$FX" simulate -q "$tmp/arm_bad.yaml" -o "$tmp/bad"
expect_in "$tmp/err" "arm_bad.yaml:23:6: point 'beam.mid' is at node 7 of body 'beam', a recovery node" "a force at a recovery node"
# an interface-only body (no --recover) names the cure
status 0 "$FX" reduce -q "$tmp/beam.inp" -i A,B -n 4 -o "$tmp/beam.h5"
sed '/mesh: beam.inp/d; /animation:/d' "$tmp/arm.yaml" >"$tmp/arm_nomesh.yaml"
status 1 "$FX" simulate -q "$tmp/arm_nomesh.yaml" -o "$tmp/bad2"
expect_in "$tmp/err" "node 7 is neither an interface node nor a recovery node of body 'beam' (reduce with --recover all" "no recovery rows"
finish spatial_view_e2e
