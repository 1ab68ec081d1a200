"""The mechanism at a few instants in the run report (issue 16), without
ParaView: a rigid four-bar (Ham's lengths: crank 1 m, coupler 2 m, rocker
2.5 m, ground 3 m) with its crank driven at 60 rpm from 1.1 rad.  The
simulate stage writes 4 snapshots (simulate --snapshots 4) at 0, 1/3, 2/3
and 1 s (each at the first step of 1 ms at or past it), the report draws
them into mechanism.svg.  Both are checked against the closed-form
positions: A = (cos a, sin a), a = 1.1 + 2 pi t, and B the intersection of
the circles |B - A| = 2 and |B - O4| = 2.5 on the assembled branch; in the
picture every drawn end point against the closed form placed by the scale
and origin that the ground line O2-O4 gives.  The same for an arm turning
in space, in the oblique view; a damaged snapshot costs the picture only,
with its file and line in the log.  Last, a mesh of 3-node beams
(B32) is drawn over each element's whole length.

Usage: report_mechanism.py FLEXCMS OUTDIR"""
import math
import os
import re
import shutil
import subprocess
import sys

fx, out = sys.argv[1:3]
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
fails = 0


def check(cond, what):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    fails += not cond


open(os.path.join(out, "bar.inp"), "w").write(
    "*NODE\n1, 0, 0\n2, 1, 0\n*ELEMENT, TYPE=B21, ELSET=BAR\n1, 1, 2\n"
    "*MATERIAL, NAME=STEEL\n*ELASTIC\n2.1e11, 0.3\n*DENSITY\n7850\n"
    "*BEAM SECTION, ELSET=BAR, MATERIAL=STEEL, SECTION=RECT\n0.02, 0.02\n")
open(os.path.join(out, "fourbar.yaml"), "w").write("""title: "rigid four-bar, crank at 60 rpm"
ground:
  points: {O2: [0, 0], O4: [3.0, 0]}
bodies:
  - {name: crank, type: rigid, mass: 0.78, com: [0.5, 0], inertia: 0.065, position: [0, 0],
     angle: 1.1, points: {O: [0, 0], A: [1.0, 0]}}
  - {name: coupler, type: rigid, mass: 1.56, com: [1.0, 0], inertia: 0.52,
     position: [0.45360, 0.89121], angle: 0.74941, points: {A: [0, 0], B: [2.0, 0]}}
  - {name: rocker, type: rigid, mass: 1.95, com: [1.25, 0], inertia: 1.015625,
     position: [3.0, 0], angle: 2.01849, points: {O: [0, 0], B: [2.5, 0]}}
joints:
  - {name: A1, type: revolute, points: [ground.O2, crank.O], angle: 1.1}
  - {name: B, type: revolute, points: [crank.A, coupler.A]}
  - {name: C, type: revolute, points: [coupler.B, rocker.B]}
  - {name: D, type: revolute, points: [ground.O4, rocker.O]}
drivers:
  - {joint: A1, rpm: 60}
analysis: {type: transient, t_end: 1.0, step: 1.0e-3}
outputs:
  window: [0, 1.0]
  channels: [angle A1]
""")
open(os.path.join(out, "pipeline.yaml"), "w").write(
    'title: "rigid four-bar"\nmodel: {mesh: bar.inp}\nsimulate: {study: fourbar.yaml}\n')
d = os.path.join(out, "run")
r = subprocess.run([fx, "run", os.path.join(out, "pipeline.yaml"), "-o", d, "-q"],
                   capture_output=True, text=True)
check(r.returncode == 0, "flexcms run exits 0 (%s)" % r.stderr.strip()[-300:])


def closed_form(t):
    """O2, O4, A, B of the rigid four-bar at time t."""
    a = 1.1 + 2 * math.pi * t
    A = (math.cos(a), math.sin(a))
    O4 = (3.0, 0.0)
    dx, dy = O4[0] - A[0], O4[1] - A[1]
    L = math.hypot(dx, dy)
    x = (2.0 ** 2 - 2.5 ** 2 + L * L) / (2 * L)      # along A -> O4
    h = math.sqrt(2.0 ** 2 - x * x)
    # the assembled branch: B to the left of A -> O4 (B(0) = (1.917, 2.258))
    B = (A[0] + x * dx / L - h * dy / L, A[1] + x * dy / L + h * dx / L)
    return (0.0, 0.0), O4, A, B


# the snapshots: 4 instants, positions against the closed form
pvd = open(os.path.join(d, "simulate", "snapshots.pvd")).read()
sets = re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', pvd)
times = [float(t) for t, _ in sets]
check(len(sets) == 4, "snapshots.pvd: 4 instants (%d)" % len(sets))
for k, t in enumerate(times):
    check(k / 3.0 - 1e-12 <= t <= k / 3.0 + 1e-3 + 1e-9,
          "snapshot %d at t = %.6g s, the first step at or past %.6g s" % (k, t, k / 3.0))
err = 0.0
for (ts, f), t in zip(sets, times):
    vtu = open(os.path.join(d, "simulate", f)).read()
    pts = re.search(r"<Points>\s*<DataArray[^>]*>([^<]*)</DataArray>", vtu).group(1).split()
    p = [(float(pts[3 * i]), float(pts[3 * i + 1])) for i in range(len(pts) // 3)]
    O2, O4, A, B = closed_form(t)
    # points: ground O2 O4, crank O A, coupler A B, rocker O B
    want = [O2, O4, O2, A, A, B, O4, B]
    if len(p) != len(want):
        check(False, "%s: 8 points (%d)" % (f, len(p)))
        continue
    err = max(err, max(math.hypot(a[0] - b[0], a[1] - b[1]) for a, b in zip(p, want)))
check(err < 1e-8, "snapshot points against the closed form: largest distance %.2e m" % err)

# the picture: 4 instants with their times, each drawn at the closed form
case = open(os.path.join(d, "report.md")).read()
check("![the mechanism](mechanism.svg)" in case, "the report shows mechanism.svg")
p = os.path.join(d, "mechanism.svg")
svg = open(p).read() if os.path.exists(p) else ""
labels = re.findall(r'class="instant">t = ([0-9.e+-]+) s<', svg)
check(len(labels) == 4 and all(abs(float(a) - b) <= 1e-3 * max(b, 1e-3)
                               for a, b in zip(labels, times)),
      "legend: 4 instants %s s" % labels)
paths = re.findall(r'<path fill="none" stroke="[^"]*" stroke-width="[^"]*" d="([^"]*)"', svg)
check(len(paths) == 4, "4 drawings of the mechanism (%d)" % len(paths))
perr = 0.0
for dd, t in zip(paths, times):
    segs = [tuple(map(float, m)) for m in
            re.findall(r"M([-0-9.]+) ([-0-9.]+)L([-0-9.]+) ([-0-9.]+)", dd)]
    O2, O4, A, B = closed_form(t)
    # the ground line is the horizontal segment of length 3 m
    g = [s for s in segs if abs(s[1] - s[3]) < 1e-9]
    if len(segs) != 4 or len(g) != 1:
        check(False, "t = %g: 4 segments, one horizontal (%s)" % (t, segs))
        continue
    x0, y0 = min(g[0][0], g[0][2]), g[0][1]
    s = abs(g[0][2] - g[0][0]) / 3.0
    px = lambda P: (x0 + s * P[0], y0 - s * P[1])      # SVG y points down
    want = [sorted([px(O2), px(O4)]), sorted([px(O2), px(A)]), sorted([px(A), px(B)]),
            sorted([px(O4), px(B)])]
    got = [sorted([(a, b), (c, e)]) for a, b, c, e in segs]
    for w in want:
        best = min(max(math.hypot(u[0] - v[0], u[1] - v[1]) for u, v in zip(w, g_))
                   for g_ in got)
        perr = max(perr, best / s)
check(perr < 2e-4, "drawn end points against the closed form: largest %.2e m "
      "(%.2f px a metre, 0.01 px printed)" % (perr, s if paths else 0))
# a damaged snapshot: the report is still written, without the picture,
# and the log names the file, the line and what was expected
snap = os.path.join(d, "simulate", sets[1][1])
lines = open(snap).read().split("\n")
bad = next(i for i, l in enumerate(lines) if "<Points>" in l) + 3
lines[bad - 1] = "0.5 zero 0"
open(snap, "w").write("\n".join(lines))
r = subprocess.run([fx, "run", os.path.join(out, "pipeline.yaml"), "-o", d, "-q"],
                   capture_output=True, text=True)
case = open(os.path.join(d, "report.md")).read()
log = open(os.path.join(d, "logs", "report.log")).read()
check(r.returncode == 0 and "## Time histories" in case and "mechanism.svg" not in case,
      "damaged snapshot: the report without the picture (exit %d)" % r.returncode)
check("no picture of the mechanism: %s:%d: malformed input: expected a coordinate, got \"zero\""
      % (os.path.basename(snap), bad) in log.replace(os.path.dirname(snap) + "/", ""),
      "damaged snapshot: the log names file, line and what was expected (%s)" % log.strip()[-200:])

# in space: a rigid arm turning about the global x axis at 60 rpm (points
# O, P = (0, 1, 0), Q = (0, 1, 0.5) of the arm; a = 2 pi t), the ground line
# O-G along x.  The picture is the oblique view that docs/run.md states:
# azimuth 35 degrees about z, elevation 30: screen x = x cos 35 - y sin 35,
# screen up = (x sin 35 + y cos 35) sin 30 + z cos 30.
sp = os.path.join(out, "spatial")
os.makedirs(sp)
shutil.copy(os.path.join(out, "bar.inp"), sp)
open(os.path.join(sp, "arm.yaml"), "w").write("""title: "spatial crank about x at 60 rpm"
dim: 3
ground:
  points: {O: [0, 0, 0], G: [1, 0, 0]}
bodies:
  - {name: arm, type: rigid, mass: 1.0, com: [0, 0.5, 0], inertia: [0.1, 0.1, 0.1],
     points: {O: [0, 0, 0], P: [0, 1, 0], Q: [0, 1, 0.5]}}
joints:
  - {name: J, type: revolute, points: [ground.O, arm.O], axis: [1, 0, 0]}
drivers:
  - {joint: J, rpm: 60}
analysis: {type: transient, t_end: 0.75, step: 1.0e-3}
outputs:
  window: [0, 0.75]
  channels: [angle J]
""")
open(os.path.join(sp, "pipeline.yaml"), "w").write(
    'title: "spatial crank"\nmodel: {mesh: bar.inp}\nsimulate: {study: arm.yaml}\n')
r = subprocess.run([fx, "run", os.path.join(sp, "pipeline.yaml"), "-o", os.path.join(sp, "run"),
                    "-q"], capture_output=True, text=True)
check(r.returncode == 0, "spatial: flexcms run exits 0 (%s)" % r.stderr.strip()[-300:])


def arm(t):
    a = 2 * math.pi * t
    rot = lambda y, z: (0.0, y * math.cos(a) - z * math.sin(a), y * math.sin(a) + z * math.cos(a))
    return [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), rot(1, 0), rot(1, 0.5)]


ca, sa, ce, se = (math.cos(math.radians(35)), math.sin(math.radians(35)),
                  math.cos(math.radians(30)), math.sin(math.radians(30)))
view = lambda x: (x[0] * ca - x[1] * sa, (x[0] * sa + x[1] * ca) * se + x[2] * ce)
p = os.path.join(sp, "run", "mechanism.svg")
svg = open(p).read() if os.path.exists(p) else ""
check("oblique view" in svg, "spatial: the oblique view")
paths = re.findall(r'<path fill="none" stroke="[^"]*" stroke-width="[^"]*" d="([^"]*)"', svg)
check(len(paths) == 4, "spatial: 4 drawings (%d)" % len(paths))
perr, s = 0.0, 0.0
for dd, t in zip(paths, [0, 0.25, 0.5, 0.75]):
    segs = [tuple(map(float, m)) for m in
            re.findall(r"M([-0-9.]+) ([-0-9.]+)L([-0-9.]+) ([-0-9.]+)", dd)]
    O, G, _, P, Q = [view(x) for x in arm(t)]
    # segments O-G (ground), O-P, P-Q in this order; the ground line gives
    # the scale and the origin
    if len(segs) != 3:
        check(False, "spatial t = %g: 3 segments (%d)" % (t, len(segs)))
        continue
    g = segs[0]
    s = math.hypot(g[2] - g[0], g[3] - g[1]) / math.hypot(G[0] - O[0], G[1] - O[1])
    px = lambda X: (g[0] + s * (X[0] - O[0]), g[1] - s * (X[1] - O[1]))
    want = [px(G), px(O), px(P), px(P), px(Q)]
    got = [(g[2], g[3]), (segs[1][0], segs[1][1]), (segs[1][2], segs[1][3]),
           (segs[2][0], segs[2][1]), (segs[2][2], segs[2][3])]
    perr = max(perr, max(math.hypot(u[0] - v[0], u[1] - v[1]) for u, v in zip(want, got)) / s)
check(len(paths) == 4 and perr < 2e-4, "spatial: drawn points against the closed form in the "
      "oblique view: largest %.2e m (%.2f px a metre)" % (perr, s))

# a 3-node beam (B32: end, middle, end) is drawn through its middle node
# over its whole length: 2 elements of a 1 m free-free beam, 4 segments
b32 = os.path.join(out, "b32")
os.makedirs(b32)
open(os.path.join(b32, "beam.inp"), "w").write(
    "*NODE\n" + "".join("%d, %g, 0, 0\n" % (i + 1, i / 4.0) for i in range(5)) +
    "*ELEMENT, TYPE=B32, ELSET=BEAM\n1, 1, 2, 3\n2, 3, 4, 5\n"
    "*MATERIAL, NAME=STEEL\n*ELASTIC\n2.1e11, 0.3\n*DENSITY\n7850\n"
    "*BEAM SECTION, ELSET=BEAM, MATERIAL=STEEL, SECTION=RECT\n0.02, 0.03\n0, 0, 1\n")
open(os.path.join(b32, "pipeline.yaml"), "w").write(
    'title: "B32"\nmodel: {mesh: beam.inp}\nassemble: {}\nmodes: {count: 8}\n')
r = subprocess.run([fx, "run", os.path.join(b32, "pipeline.yaml"), "-o", os.path.join(b32, "run"),
                    "-q"], capture_output=True, text=True)
check(r.returncode == 0, "B32 beam: flexcms run exits 0 (%s)" % r.stderr.strip()[-300:])
p7 = os.path.join(b32, "run", "mode_7.svg")
und = re.findall(r'<path fill="none" stroke="[^"]*" stroke-width="[^"]*" d="([^"]*)"',
                 open(p7).read() if os.path.exists(p7) else "")
segs = [tuple(map(float, m)) for m in
        re.findall(r"M([-0-9.]+) ([-0-9.]+)L([-0-9.]+) ([-0-9.]+)", und[0] if und else "")]
xs = sorted(set([s_[0] for s_ in segs] + [s_[2] for s_ in segs]))
step = (xs[-1] - xs[0]) / 4 if len(xs) > 1 else 0
check(len(segs) == 4 and len(xs) == 5 and
      all(abs(xs[i] - xs[0] - i * step) < 0.02 for i in range(5)),
      "B32: 4 segments through the 5 nodes, evenly (%d segments, x %s)" % (len(segs), xs))
print("report_mechanism: %d failed" % fails)
sys.exit(1 if fails else 0)
