#!/usr/bin/env python3
"""The bundled study data/studies/kr5-flexible runs (run.sh, mesh size
0.04), and its figures hold what they must:

- the pipeline (pipeline.yaml: the link stage, reduce, kr5-one.yaml) made
  each link's deck and body: the link stage's FE mass is the URDF mass
  (1e-12), the case report has the section "Link from the URDF", and the
  robot with that link alone flexible deviates from the rigid motion
  (between 1e-7 and 1e-3 m);
- the rigid robot's tool deviation from its own forward kinematics is
  round-off (1e-12 m), the flexible robot's is not (above 1e-7 m) and stays
  small for solid castings (below 1e-3 m);
- the locked arm has 16 degrees of freedom (8 modes kept per flexible link,
  every joint prescribed) and its lowest frequency is at most the lowest
  fixed-interface frequency of either link (Rayleigh: that mode, the rest of
  the arm still, is an admissible motion of the locked arm), 0.1 % slack
  for the gravity and constraint-force stiffness.

Usage: kr5_flexible.py FLEXCMS_DIR REPO_ROOT WORKDIR
"""
import json
import os
import shutil
import subprocess
import sys

fxdir, root, work = (os.path.abspath(a) for a in sys.argv[1:4])
shutil.rmtree(work, ignore_errors=True)
env = dict(os.environ, PATH=fxdir + os.pathsep + os.environ["PATH"])
p = subprocess.run(["sh", os.path.join(root, "data", "studies", "kr5-flexible", "run.sh"), work,
                    "0.04"], env=env, capture_output=True, text=True)
if p.returncode:
    sys.exit("run.sh failed: " + p.stderr)
fails = []


def peak(name, ch):
    return next(c["peak"] for c in json.load(open(os.path.join(work, name)))["channels"]
                if c["name"] == ch)


dr, df = peak("rigid.json", "palm.tool.dev"), peak("flexible.json", "palm.tool.dev")
lin = json.load(open(os.path.join(work, "linearize.json")))
f1 = lin["frequencies_hz"][0]
links = os.path.join(work, "links")
fi = min(json.load(open(os.path.join(links, "link=" + l, ".run", "reduce.json")))["freq_hz"][0]
         for l in ("bicep", "forearm"))
for l in ("bicep", "forearm"):
    case = os.path.join(links, "link=" + l)
    lj = json.load(open(os.path.join(case, ".run", "link.json")))
    dm = abs(lj["fe"]["mass"] / lj["urdf_inertial"]["mass"] - 1)
    d1 = next(c["peak"] for c in json.load(open(os.path.join(case, ".run", "simulate.json")))
              ["channels"] if c["name"] == "palm.tool.dev")
    print(f"  pipeline {l}: FE mass {lj['fe']['mass']:.6g} kg ({dm:.1e} off the URDF's), "
          f"alone flexible: tool deviation {d1:.2e} m", file=sys.stderr)
    if not dm < 1e-12:
        fails.append(f"{l}: FE mass {dm} off")
    if "## Link from the URDF" not in open(os.path.join(case, "report.md")).read():
        fails.append(f"{l}: no link section in the report")
    if not 1e-7 < d1 < 1e-3:
        fails.append(f"{l} alone flexible: deviation {d1}")
print(f"kr5-flexible: tool deviation rigid {dr:.2e} m, flexible {df:.2e} m; locked arm "
      f"{lin['dofs']} DOFs, first {f1:.1f} Hz, lowest fixed-interface {fi:.1f} Hz",
      file=sys.stderr)
if not dr < 1e-12:
    fails.append(f"rigid deviation {dr}")
if not 1e-7 < df < 1e-3:
    fails.append(f"flexible deviation {df}")
if lin["dofs"] != 16:
    fails.append(f"locked arm DOFs {lin['dofs']}")
if not 0 < f1 <= fi * 1.001:
    fails.append(f"first locked-arm frequency {f1} against {fi}")
if fails:
    sys.exit("kr5_flexible: " + "; ".join(fails))
print("kr5_flexible: ok", file=sys.stderr)
