"""Seed 004: the high-speed four-bar whose follower is the plate with holes
(plane-stress quadrilaterals), stress at the plate's gauges, vibration
analysis against quasi-static, through `flexcms run`.

The seed publishes no numbers for its mechanism (no dimensions, and its
figures of stress against crank angle are not in the text), so the checks
are against independent quasi-static solutions:
- the same mechanism at 100 rpm, its stress scaled by (rpm / 100)^2 (the
  rigid-body loads of a crank at constant speed grow with its square; at
  100 rpm the plate's elastic inertia is negligible), against
- the quasi-static response of the fast run itself, K q = Q(t) with the
  elastic inertia and damping dropped (q + K^-1 (M q'' + D q')).
They agree at the seed's 5000 rpm, where our plate's first pinned-frame
mode (kHz) is far above the crank harmonics, so the vibration adds less than
2 % there; at 20000 rpm it adds more than 30 % (the seed's conclusion: a
quasi-static design underestimates the stress at high speed).

Usage: seed004.py FLEXCMS GMSH STUDIES_DIR OUTDIR"""
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

fx, gmsh, studies, out = sys.argv[1:5]
shutil.rmtree(out, ignore_errors=True)
fails = 0
pipeline = os.path.join(studies, "follower-plate", "pipeline.yaml")


def check(cond, what):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    fails += not cond


def run(rpm):
    d = os.path.join(out, "rpm%d" % rpm)
    r = subprocess.run([fx, "run", pipeline, "-o", d, "--gmsh", gmsh, "--set", "rpm=%d" % rpm],
                       capture_output=True, text=True)
    check(r.returncode == 0, "rpm %d: flexcms run exits 0 (%s)" % (rpm, r.stderr.strip()[-400:]))
    return d, r.stderr          # the stage lines


def stress(d):
    with open(os.path.join(d, ".run", "stress.json")) as f:
        s = json.load(f)
    return s, {c["name"]: c for c in s["channels"]}


d, outtext = run(5000)
s, ch = stress(d)
check("stress " in outtext and "simulate-qs" in outtext, "5000 rpm: the stress and slow-run "
      "stages ran")
check(s["slow"]["factor"] == 2500.0, "quasi-static factor (5000 / 100)^2 = 2500 (got %g)"
      % s["slow"]["factor"])
for g in s["gauges"]:
    dist = math.hypot(g["centre"][0] - g["at"][0], g["centre"][1] - g["at"][1])
    check(dist < 0.003, "gauge %s: element %d centre %.1f mm from the point asked"
          % (g["name"], g["element"], 1e3 * dist))
names = [g["name"] for g in s["gauges"]]
# run's recovery against flexcms simulate's own gauge channel (gauge follower.1:
# the body's first gauge, the same strain rows through dyn's basis)
with open(os.path.join(d, ".run", "simulate.json")) as f:
    sim = {c["name"]: c for c in json.load(f)["channels"]}
for key, mine in (("peak", "peak"), ("rms", "rms")):
    a, b = ch["edge.strain_xx"][mine], sim["follower.g1.exx"][key]
    check(abs(a - b) <= 1e-6 * abs(b), "edge strain_xx %s: run's recovery %.9g, simulate's gauge "
          "channel %.9g (1e-6)" % (key, a, b))
for n in names:
    vib, qs, ni = (ch[n + k]["peak"] for k in (".stress_xx", ".qs.stress_xx", ".ni.stress_xx"))
    check(abs(qs - ni) <= 5e-3 * qs, "%s: the two quasi-static solutions agree: slow run %.4g "
          "MPa, inertia dropped %.4g MPa (0.5 %%)" % (n, qs / 1e6, ni / 1e6))
    check(0.99 <= vib / qs <= 1.02, "%s: at 5000 rpm vibration / quasi-static = %.4f (in 0.99 "
          ".. 1.02: the plate's modes are far above the crank harmonics)" % (n, vib / qs))
    check(10e6 < qs < 100e6, "%s: quasi-static peak %.4g MPa at 5000 rpm (plausible for a "
          "1 kg steel follower: 10 .. 100 MPa)" % (n, qs / 1e6))
# sample by sample over the window (one crank revolution)
rows = list(csv.reader(open(os.path.join(d, "stress.csv"))))
head = rows[0]
col = {h.split(" (")[0]: i for i, h in enumerate(head)}
t0, t1 = s["window"]
data = [[float(x) for x in r] for r in rows[1:] if t0 <= float(r[0]) <= t1]
for n in names:
    a, b = col[n + ".qs.stress_xx"], col[n + ".ni.stress_xx"]
    pk = max(abs(r[a]) for r in data)
    err = max(abs(r[a] - r[b]) for r in data if not math.isnan(r[b]))
    check(err <= 0.01 * pk, "%s: quasi-static curves agree at every crank angle: max "
          "difference %.2f %% of the peak (1 %%)" % (n, 100 * err / pk))
ang = [r[col["A1.angle"]] for r in data]
check(abs(ang[0]) < 1 and abs(ang[-1] - 360) < 1,
      "stress plotted over one revolution, crank angle %.1f .. %.1f degrees" % (ang[0], ang[-1]))
rep = open(os.path.join(d, "report.md")).read()
for sec in ("## Stress at the gauges", "vibration / quasi-static", "stress_edge.svg"):
    check(sec in rep, "report has '%s'" % sec)
check(os.path.exists(os.path.join(d, "stress_edge.svg")), "stress_edge.svg written")
# the gauge table says the unit of its coordinates (issue 16) and shows
# each element's centre as stress.json has it
check("| gauge | element (centre, m) |" in rep, "gauge table: centre coordinates in m")
for g in s["gauges"]:
    mo = re.search(r"\| %s \| %d \(([-0-9.e+]+), ([-0-9.e+]+)\) \|" % (re.escape(g["name"]),
                                                                       g["element"]), rep)
    check(mo is not None and all(abs(float(mo.group(k + 1)) - g["centre"][k]) <=
                                 5e-4 * abs(g["centre"][k]) for k in range(2)),
          "gauge %s: the table's centre %s m, 4 digits of stress.json's %s"
          % (g["name"], mo and mo.groups(), g["centre"][:2]))
# run again: every stage is up to date, the stress too (only the report,
# of this run, is written again)
r = subprocess.run([fx, "run", pipeline, "-o", d, "--gmsh", gmsh, "--set", "rpm=5000"],
                   capture_output=True, text=True)
ran = [l for l in r.stderr.splitlines() if "flexcms " in l and not l.startswith("report ")]
check(r.returncode == 0 and "stress    up to date (skipped)" in r.stderr and " ran" not in r.stderr
      and not ran,
      "second run skips every stage, stress included")

d, _ = run(20000)
s, ch = stress(d)
ratio = ch["edge.stress_xx"]["peak"] / ch["edge.qs.stress_xx"]["peak"]
check(ratio > 1.3, "edge: at 20000 rpm vibration / quasi-static = %.3f (> 1.3: the "
      "quasi-static design underestimates the stress)" % ratio)
print("seed004: %d failed" % fails)
sys.exit(fails != 0)
