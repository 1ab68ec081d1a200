#!/bin/sh
# Output points at nodes that are not interface nodes, planar: a steel
# cantilever of 10 B23 beams (1 m, 20 x 20 mm) reduced with its root and
# tip as the interface and --recover all, clamped to ground at an angle
# of 0.5 rad and loaded at the tip by a fixed global force; the static
# start solves K q = Q.  The points at nodes 4 and 7 (x = 0.3, 0.6) come
# from the stored rows of T, placed at the body file's recovery
# coordinates: their elastic displacement (body frame) and position
# against Euler-Bernoulli statics, u = P_x x / EA, v = P_y x^2 (3 L - x) /
# (6 EI), to 1e-9 of the tip deflection (the tip is an interface node, so
# the constraint modes hold the exact static answer).  The spatial case is
# in spatial_view_e2e.  Usage: recovery_point_e2e.sh FLEXCMS
FX=$1
. "$(dirname "$0")/../e2e/lib.sh"

{
    echo "*NODE"
    awk 'BEGIN { for (i = 0; i <= 10; i++) printf "%d, %.17g, 0\n", i + 1, i / 10 }'
    echo "*ELEMENT, TYPE=B23, ELSET=BEAM"
    awk 'BEGIN { for (i = 1; i <= 10; i++) printf "%d, %d, %d\n", i, i, i + 1 }'
    printf '*NSET, NSET=A\n1\n*NSET, NSET=B\n11\n'
    printf '*MATERIAL, NAME=STEEL\n*ELASTIC\n2.1e11, 0.3\n*DENSITY\n7850\n'
    printf '*BEAM SECTION, ELSET=BEAM, MATERIAL=STEEL, SECTION=RECT\n0.02, 0.02\n'
} >"$tmp/beam.inp"
cat >"$tmp/arm.yaml" <<'YAML'
title: "planar cantilever, static tip load"
ground:
  points: {O: [0.1, 0.2]}
bodies:
  - name: beam
    type: flexible
    file: beam.h5
    reference: clamped
    nodes: [1]
    modes: all
    stiffening: off          # linear statics: the tip load's axial part would stiffen it
    position: [0.1, 0.2]
    angle: 0.5
    points: {A: 1, tip: 11, p4: 4, p7: 7}
joints:
  - {name: clamp, type: fixed, points: [ground.O, beam.A]}
forces:
  - {point: beam.tip, fx: "300", fy: "-40"}
analysis: {t_end: 0.001, step: 0.001, start: static}
outputs:
  channels: [elastic beam.p4, elastic beam.p7, position beam.p4, position beam.p7]
YAML
status 0 "$FX" reduce -q "$tmp/beam.inp" -i A,B -n 4 --recover all -o "$tmp/beam.h5"
status 0 "$FX" simulate -q --json "$tmp/arm.yaml" -o "$tmp/sim"
/usr/bin/python3 - "$tmp/out" <<'PY' || fails=$((fails + 1))
import json, math, sys
L, E, a = 1.0, 2.1e11, 0.02
EA, EI = E * a * a, E * a ** 4 / 12
th = 0.5
c, s = math.cos(th), math.sin(th)
f = [300.0, -40.0]
fb = [c * f[0] + s * f[1], -s * f[0] + c * f[1]]      # A' f
def u_body(x):
    return [fb[0] * x / EA, fb[1] * x * x * (3 * L - x) / (6 * EI)]
scale = abs(u_body(L)[1])
j = json.load(open(sys.argv[1]))
mean = {ch["name"]: ch["mean"] for ch in j["channels"]}
for name, x in (("p4", 0.3), ("p7", 0.6)):
    u = u_body(x)
    p = [x + u[0], u[1]]
    want = [0.1 + c * p[0] - s * p[1], 0.2 + s * p[0] + c * p[1]]
    for k, comp in enumerate("xy"):
        got = mean["beam.%s.u%s" % (name, comp)]
        gp = mean["beam.%s.%s" % (name, comp)]
        print("%s: u%s %.10g (closed form %.10g), %s %.10g (%.10g)"
              % (name, comp, got, u[k], comp, gp, want[k]))
        assert abs(got - u[k]) < 1e-9 * scale, (name, comp, got, u[k])
        assert abs(gp - want[k]) < 1e-9 * scale, (name, comp, gp, want[k])
PY
finish recovery_point_e2e
