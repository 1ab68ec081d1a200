"""Seed 001: the four-bar at 308.44 rpm with its aluminium coupler as a
plane-stress strip (data/studies/fourbar-coupler/strip.yaml: 141 x 2
incompatible-mode quadrilaterals, end edges tied to joint centre nodes,
midspan gauge at the outer fibre) against the beam variant (pipeline.yaml:
20 Euler-Bernoulli beams) and the measured RMS midspan strain, and the
strip's rocker-length sweep 240-280 mm.

- The strip's first free-free bending mode against Euler-Bernoulli, 109.08 Hz.
- RMS midspan strain at rocker 260 mm: strip against beam within 1 % (two
  discretizations of the same rectangle; the strip adds shear and the joints'
  end edges).  The measured 1.34e-4 is printed beside them, not asserted: the
  model stays below it (the documented, unexplained gap; docs/dyn-studies.md),
  and a test must not pin a gap.
- The case report's "Against references" rows: the RMS of stress.json, the
  reference values of the pipeline file, and their difference computed here.
- Sweep: the RMS strain rises with the rocker length (the seed's Fig. 6).
- Crank and rocker flexible as well (seed001/fourbar-flexible.yaml): the
  runs finish with finite strains, a flexible rocker leaves the coupler's
  RMS as it is (its joints do not move with its bending modes), and the first 0.2 s after the full-speed start are
  above the steady state (the window of the seed's ANSYS figure); the
  figures against the measurement and ANSYS are printed, not asserted.

Usage: seed001.py FLEXCMS STUDIES_DIR OUTDIR"""
import json
import math
import os
import re
import shutil
import subprocess
import sys

fx, studies, out = sys.argv[1:4]
shutil.rmtree(out, ignore_errors=True)
fails = 0
folder = os.path.join(studies, "fourbar-coupler")


def check(cond, what):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    fails += not cond


def run(pipeline, d, *extra):
    r = subprocess.run([fx, "run", os.path.join(folder, pipeline), "-o", d, "-q", *extra],
                       capture_output=True, text=True)
    check(r.returncode == 0, "%s %s: flexcms run exits 0 (%s)" % (pipeline, " ".join(extra),
                                                                 r.stderr.strip()[-400:]))


def channel(path, name):
    with open(path) as f:
        for c in json.load(f)["channels"]:
            if c["name"] == name:
                return c
    return None


strip = os.path.join(out, "strip")
run("strip.yaml", strip, "--jobs", "2")
beam = os.path.join(out, "beam")
run("pipeline.yaml", beam, "--set", "rocker=0.260")
with open(os.path.join(strip, "rocker=0.260", ".run", "compare.json")) as f:
    c = json.load(f)
f1 = c["full_hz"][c["rigid_modes"]]
check(abs(f1 - 109.08) < 1e-3 * 109.08, "strip: first free-free bending %.3f Hz vs Euler-"
      "Bernoulli 109.08 Hz (0.1 %%)" % f1)
es = channel(os.path.join(strip, "rocker=0.260", ".run", "stress.json"), "mid.strain_xx")["rms"]
eb = channel(os.path.join(beam, ".run", "simulate.json"), "coupler.mid.strain")["rms"]
check(abs(es - eb) <= 0.01 * eb, "RMS midspan strain, rocker 260 mm: strip %.4e, beam %.4e "
      "(%+.2f %%, within 1 %%)" % (es, eb, 100 * (es - eb) / eb))
for v, what in ((es, "strip"), (eb, "beam")):
    print("info %s: RMS midspan strain %.4e, %+.1f %% against the measured 1.34e-4"
          % (what, v, 100 * (v / 1.34e-4 - 1)))
rms = []
for r in ("0.240", "0.250", "0.260", "0.270", "0.280"):
    rms.append(channel(os.path.join(strip, "rocker=" + r, ".run", "stress.json"),
                       "mid.strain_xx")["rms"])
check(all(b > a for a, b in zip(rms, rms[1:])), "strip sweep: RMS strain rises with the rocker "
      "length, %s (seed 001, Fig. 6)" % " ".join("%.4e" % x for x in rms))
rep = open(os.path.join(strip, "report.md")).read()
check("mid.strain_xx RMS" in rep and "sweep_1.svg" in rep, "sweep report tabulates and plots "
      "mid.strain_xx")
rep = open(os.path.join(strip, "rocker=0.260", "report.md")).read()
refs = re.findall(r"- \{name: (\S+), rms: ([0-9.e+-]+), what: \"([^\"]*)\"\}",
                  open(os.path.join(folder, "strip.yaml")).read())
rows = re.findall(r"^\| (\S+) \| ([0-9.e+-]+) \| ([0-9.e+-]+) \| ([0-9.+-]+) % \| (.*) \|$",
                  rep.split("## Against references", 1)[-1], re.M)
check("## Against references" in rep and len(refs) == 2 and len(rows) == len(refs),
      "case report has a row per reference of strip.yaml (%d rows, %d references)"
      % (len(rows), len(refs)))
for (name, ref, what), (rname, v, rv, diff, rwhat) in zip(refs, rows):
    ref, v, rv, diff = float(ref), float(v), float(rv), float(diff)
    want = 100 * (es - ref) / ref
    check(rname == name and rwhat == what and abs(v - es) <= 5e-4 * es and rv == ref
          and abs(diff - want) <= 0.05 + 1e-3 * abs(want),
          "report row %s: RMS %.4g (stress.json %.4g), reference %.4g, difference %+.1f %% "
          "(computed here %+.2f %%)" % (what, v, es, rv, diff, want))


# Crank and rocker flexible as well (data/studies/seed001/fourbar-flexible.yaml,
# the coupler's section on all three links), against the coupler alone
# (fourbar.yaml).  Printed, not asserted: how far each is from the
# measurement (a test must not pin a gap).  Asserted: each run finishes with
# finite strains; a flexible rocker leaves the coupler's RMS as it is (to
# 1e-9; measured 2e-13): pinned at both joints, its kept bending modes do
# not move them, so the coupler's ends move as with the rigid rocker (its
# axial mode, near 4.9 kHz, is not kept); and the start-up transient: over
# the first 0.2 s after the full-speed start (the window of the seed's
# ANSYS figure) the RMS is above the steady state's.
s1 = os.path.join(studies, "seed001")


def history(study, d):
    r = subprocess.run([fx, "simulate", "-q", study, "-o", d], capture_output=True, text=True)
    check(r.returncode == 0, "%s: flexcms simulate exits 0 (%s)" % (os.path.basename(study),
                                                                   r.stderr.strip()[-400:]))
    t, e = [], []
    with open(os.path.join(d, "history.csv")) as f:
        rows = [ln.strip().split(",") for ln in f if not ln.startswith("#")]
    col = rows[0].index("coupler.mid.strain (-)")
    for row in rows[1:]:
        t.append(float(row[0]))
        e.append(float(row[col]))
    check(all(math.isfinite(x) for x in e), "%s: %d finite strains" % (os.path.basename(study),
                                                                       len(e)))

    def rms(a, b):
        w = [x for tt, x in zip(t, e) if a <= tt <= b]
        return math.sqrt(sum(x * x for x in w) / max(len(w), 1))
    return rms(1.1107, 1.5), rms(0, 0.2)


flex = open(os.path.join(s1, "fourbar-flexible.yaml")).read()
rigid_crank = open(os.path.join(s1, "fourbar.yaml")).read()
rigid_crank = rigid_crank[rigid_crank.index("  - name: crank"):rigid_crank.index("  - name: coupler")]
cr = flex[:flex.index("  - name: crank")] + rigid_crank + flex[flex.index("  - name: coupler"):]
os.makedirs(os.path.join(out, "flex"), exist_ok=True)
one, one0 = history(os.path.join(s1, "fourbar.yaml"), os.path.join(out, "flex", "coupler"))
allf, allf0 = history(os.path.join(s1, "fourbar-flexible.yaml"), os.path.join(out, "flex", "all"))
tmp_yaml = os.path.join(out, "flex", "rocker.yaml")
with open(tmp_yaml, "w") as f:
    f.write(cr.replace("file: ", "file: " + s1 + "/").replace("mesh: ", "mesh: " + s1 + "/"))
rock, rock0 = history(tmp_yaml, os.path.join(out, "flex", "rocker"))
check(abs(rock - one) <= 1e-9 * one, "RMS midspan strain, rocker flexible too: %.6e, coupler "
      "alone %.6e (%.1e relative, within 1e-9)" % (rock, one, abs(rock - one) / one))
check(one0 > one, "start-up: RMS over the first 0.2 s %.4e above the steady state's %.4e"
      % (one0, one))
for what, v, v0 in (("coupler alone", one, one0), ("rocker flexible too", rock, rock0),
                    ("all three flexible", allf, allf0)):
    print("info %s: RMS midspan strain %.4e (%+.0f %% against the measured 1.34e-4); first "
          "0.2 s %.4e (%+.0f %% against ANSYS's 1.38e-4 over its first 0.2 s)"
          % (what, v, 100 * (v / 1.34e-4 - 1), v0, 100 * (v0 / 1.38e-4 - 1)))
print("seed001: %d failed" % fails)
sys.exit(fails != 0)
