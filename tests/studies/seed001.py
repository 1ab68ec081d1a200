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

Usage: seed001.py FLEXCMS STUDIES_DIR OUTDIR"""
import json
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
print("seed001: %d failed" % fails)
sys.exit(fails != 0)
