#!/usr/bin/python3
"""Seed 001's rocker-length sweep (Fig. 6): the four-bar of fourbar.yaml with
rocker lengths 240..280 mm, everything else fixed; prints the RMS and peak
midspan coupler strain at steady state for each.

Usage: rocker_sweep.py FLEXCMS [OUTDIR]"""
import json, math, os, re, subprocess, sys, tempfile

here = os.path.dirname(os.path.abspath(__file__))
fx = sys.argv[1]
out = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp()
os.makedirs(out, exist_ok=True)
base = open(os.path.join(here, "fourbar.yaml")).read()
l1, l2, l3 = 0.250, 0.110, 0.280

def poses(l4):
    # crank at 0: B = (l2, 0); C on the circles |C - B| = l3, |C - O4| = l4
    bx, by = l2, 0.0
    dx, dy = l1 - bx, -by
    d = math.hypot(dx, dy)
    a = (l3 * l3 - l4 * l4 + d * d) / (2 * d)
    h = math.sqrt(l3 * l3 - a * a)
    cx, cy = bx + a * dx / d - h * dy / d, by + a * dy / d + h * dx / d
    return math.atan2(cy - by, cx - bx), math.atan2(cy, cx - l1)

print("rocker_mm  rms_strain  peak_strain")
for mm in (240, 250, 260, 270, 280):
    l4 = mm / 1000.0
    a3, a4 = poses(l4)
    m4 = 2770 * 40e-6 * l4
    y = base
    y = re.sub(r"mass: 0.02881.*", "mass: %.6g" % m4, y)
    y = re.sub(r"com: \[0.130, 0\]", "com: [%.6g, 0]" % (l4 / 2), y)
    y = re.sub(r"inertia: 1.623e-4", "inertia: %.6g" % (m4 * l4 * l4 / 12), y)
    y = re.sub(r"B: \[0.260, 0\]", "B: [%.6g, 0]" % l4, y)
    y = re.sub(r"angle: 1.173", "angle: %.6f" % a3, y)
    y = re.sub(r"angle: 1.692", "angle: %.6f" % a4, y)
    y = y.replace("file: coupler.h5", "file: " + os.path.join(here, "coupler.h5"))
    y = y.replace("mesh: coupler.inp", "mesh: " + os.path.join(here, "coupler.inp"))
    y = y.replace("  animation: {every: 100}\n", "")
    path = os.path.join(out, "rocker_%d.yaml" % mm)
    open(path, "w").write(y)
    r = subprocess.run([fx, "simulate", "-q", "--json", path, "-o", path[:-5] + ".out"],
                       capture_output=True, text=True, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    if r.returncode:
        sys.exit(r.stderr)
    ch = {c["name"]: c for c in json.loads(r.stdout)["channels"]}
    s = ch["coupler.mid.strain"]
    print("%9d  %10.4g  %11.4g" % (mm, s["rms"], s["peak"]))
