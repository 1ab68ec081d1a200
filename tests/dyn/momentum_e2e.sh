#!/bin/sh
# Free bodies given initial velocities (body keys velocity and
# angular_velocity) and the momentum channel, against closed forms: a free
# rigid body's centre of mass moves uniformly with v_G = v + w x (A c), its
# linear momentum m v_G and its angular momentum about the origin
# r_G x m v_G + A I_G A' w stay at their initial values.  Planar and
# spatial; the integrator conserves them to O(h^2) (h = 1e-3: 3e-7 of
# the momenta's scale planar, 6e-9 spatial; 2e-6 asked), the centre's path
# to 1e-6 m (history.csv rounds to 9 digits).  Usage: momentum_e2e.sh FLEXCMS
FX=$1
. "$(dirname "$0")/../e2e/lib.sh"

cat >"$tmp/free2.yaml" <<'YAML'
title: "free planar body"
bodies:
  - {name: plate, type: rigid, mass: 2.0, com: [0.1, 0.05], inertia: 0.03,
     position: [0.5, -0.2], angle: 0.3, velocity: [1.0, 2.0], angular_velocity: 3.0,
     points: {G: [0.1, 0.05]}}
joints: []
analysis: {t_end: 1.0, step: 1.0e-3}
outputs:
  window: [0, 1.0]
  channels: [position plate.G, momentum]
YAML
cat >"$tmp/free3.yaml" <<'YAML'
title: "free spatial body"
dim: 3
bodies:
  - {name: brick, type: rigid, mass: 3.0, com: [0.1, 0, 0.05], inertia: [0.02, 0.03, 0.04],
     position: [0.2, 0.1, 0], rotation: {axis: [0, 0, 1], angle: 0.5},
     velocity: [0.5, 0, 0.2], angular_velocity: [0.3, 0.2, 1.0], points: {G: [0.1, 0, 0.05]}}
joints: []
analysis: {t_end: 1.0, step: 1.0e-3}
outputs:
  window: [0, 1.0]
  channels: [position brick.G, momentum]
YAML
status 0 "$FX" simulate -q --json "$tmp/free2.yaml" -o "$tmp/s2"
cp "$tmp/out" "$tmp/s2.json"
status 0 "$FX" simulate -q --json "$tmp/free3.yaml" -o "$tmp/s3"
cp "$tmp/out" "$tmp/s3.json"
/usr/bin/python3 - "$tmp/s2.json" "$tmp/s2/history.csv" "$tmp/s3.json" "$tmp/s3/history.csv" <<'PY' || fails=$((fails + 1))
import csv, json, math, sys

def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

def check(js, hist, m, R, A, c, IG, v, w, tag, tag_point):
    Ac = [sum(A[i][k] * c[k] for k in range(3)) for i in range(3)]
    vG = [v[i] + cross(w, Ac)[i] for i in range(3)]
    rG = [R[i] + Ac[i] for i in range(3)]
    P = [m * x for x in vG]
    Iw = [sum(A[i][k] * sum(IG[k][l] * sum(A[j][l] * w[j] for j in range(3))
                            for l in range(3)) for k in range(3)) for i in range(3)]
    H = [cross(rG, P)[i] + Iw[i] for i in range(3)]
    ch = {c["name"]: c for c in json.load(open(js))["channels"]}
    names = ["px", "py", "pz", "hx", "hy", "hz"]
    want = P + H
    scale = math.sqrt(sum(x * x for x in P)) + math.sqrt(sum(x * x for x in H))
    worst = 0.0
    for k, nm in enumerate(names):
        key = "momentum." + nm
        if key not in ch:
            continue
        for f in ("min", "max"):
            worst = max(worst, abs(ch[key][f] - want[k]))
    print("%s: momentum within %.2g of the closed form (scale %.3g)" % (tag, worst, scale))
    assert worst < 2e-6 * scale, worst
    rows = [r for r in csv.reader(open(hist)) if r and not r[0].startswith("#")]
    head, last = rows[0], rows[-1]
    t = float(last[0])
    assert abs(t - 1.0) < 1e-12, t
    err = 0.0
    for i, axis in enumerate("xyz"):
        col = [k for k, h in enumerate(head) if h.startswith(tag_point + ".G." + axis + " ")]
        if col:
            err = max(err, abs(float(last[col[0]]) - (rG[i] + vG[i] * t)))
        elif i < 2:
            raise AssertionError("no column %s.G.%s in %s" % (tag_point, axis, head))
    print("%s: centre of mass at t = 1 s within %.2g m of r_G + v_G t" % (tag, err))
    assert err < 1e-6, err

th = 0.3
A2 = [[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]]
check(sys.argv[1], sys.argv[2], 2.0, [0.5, -0.2, 0], A2, [0.1, 0.05, 0],
      [[0, 0, 0], [0, 0, 0], [0, 0, 0.03]], [1.0, 2.0, 0], [0, 0, 3.0], "planar", "plate")
th = 0.5
A3 = [[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]]
check(sys.argv[3], sys.argv[4], 3.0, [0.2, 0.1, 0], A3, [0.1, 0, 0.05],
      [[0.02, 0, 0], [0, 0.03, 0], [0, 0, 0.04]], [0.5, 0, 0.2], [0.3, 0.2, 1.0], "spatial", "brick")
PY
# A velocity of the wrong length names the key.
sed 's/velocity: \[1.0, 2.0\]/velocity: [1.0, 2.0, 3.0]/' "$tmp/free2.yaml" >"$tmp/bad.yaml"
status 1 "$FX" simulate -q "$tmp/bad.yaml" -o "$tmp/bad"
expect_in "$tmp/err" "velocity \[vx, vy\]" "bad velocity"
finish momentum_e2e
