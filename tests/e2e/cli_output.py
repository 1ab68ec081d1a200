"""What every sub-command (but `run`, whose stages have their own test)
prints, on the bundled data:

- with --json exactly one JSON document on stdout (json.loads refuses
  anything before or after it), also with -v, whose log lines go to
  stderr; the phase timings inside it ("timings_s") where the command
  times phases;
- without --json a summary on stdout and no "time per phase" there;
- with -q nothing on stdout (errors only);
- with -v the time per phase and the peak memory on stderr;
- on bad input an error on stderr and nothing on stdout, with --json too.

Usage: cli_output.py FLEXCMS DATA_DIR OUTDIR"""
import json
import os
import shutil
import subprocess
import sys

fx, data, out = (os.path.abspath(a) for a in sys.argv[1:4])
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
fails = []
coupler = os.path.join(data, "studies", "seed001", "coupler.inp")
body = os.path.join(data, "studies", "seed001", "coupler.h5")
fourbar = os.path.join(data, "studies", "seed001", "fourbar.yaml")
arm = os.path.join(data, "studies", "irb6-arm", "arm-rigid.yaml")
bar = os.path.join(data, "examples", "bar10_K.mtx")

# command, arguments, times phases
cases = [
    ("inspect", [bar], True),
    ("assemble", [coupler, "--mtx", "mtx"], True),
    ("modes", [coupler, "-n", "4"], True),
    ("modes", ["mtx", "-n", "4"], True),
    ("reduce", [coupler, "-i", "A,B", "-n", "3", "-o", "b.h5"], True),
    ("compare", [coupler, "-i", "A,B", "-n", "3", "--sweep", "1,3"], True),
    ("info", [body], False),
    ("export", [body, "--mtx", "exp"], False),
    ("simulate", [fourbar, "-o", "sim", "--t-end", "0.01"], True),
    ("linearize", [arm, "--equilibrium", "--modes", "3"], True),
    ("frf", [body, "--fix", "1", "--input", "21:UY", "--output", "11:UY", "--band", "10:500",
             "--points", "20"], True),
]


def run(args):
    return subprocess.run([fx] + args, cwd=out, capture_output=True, text=True,
                          timeout=120)


for cmd, args, timed in cases:
    what = " ".join([cmd] + args)
    for extra in ([], ["-v"]):
        r = run([cmd, "--json"] + extra + args)
        if r.returncode != 0:
            fails.append(f"{what} --json {extra}: exit {r.returncode}: {r.stderr}")
            continue
        try:
            doc = json.loads(r.stdout)
        except ValueError as e:
            fails.append(f"{what} --json {extra}: stdout is not one JSON document ({e}):"
                         f" {r.stdout[:300]!r}")
            continue
        if not isinstance(doc, dict):
            fails.append(f"{what} --json: not an object")
        elif timed and not isinstance(doc.get("timings_s"), dict):
            fails.append(f"{what} --json: no timings_s object")
    r = run([cmd] + args)
    if r.returncode != 0 or not r.stdout.strip():
        fails.append(f"{what}: exit {r.returncode}, stdout {r.stdout!r}")
    if "time per phase" in r.stdout:
        fails.append(f"{what}: the time per phase is on stdout")
    r = run([cmd, "-q"] + args)
    if r.returncode != 0 or r.stdout:
        fails.append(f"{what} -q: exit {r.returncode}, stdout {r.stdout[:200]!r}")
    if timed:
        r = run([cmd, "-v"] + args)
        if "time per phase" not in r.stderr or "peak memory" not in r.stderr:
            fails.append(f"{what} -v: no time per phase and peak memory on stderr: "
                         f"{r.stderr[-300:]!r}")
        if "time per phase" in r.stdout:
            fails.append(f"{what} -v: the time per phase is on stdout")

# Bad input: the error on stderr, stdout empty (no half JSON document).
with open(os.path.join(out, "bad.inp"), "w") as f:
    f.write("*NODE\n1, 0, 0\n*ELEMENT, TYPE=B21\n1, 1, 2\n")
for cmd, args in [("assemble", ["bad.inp"]), ("modes", ["bad.inp"]),
                  ("reduce", ["bad.inp", "-i", "1", "-n", "1", "-o", "x.h5"]),
                  ("compare", ["bad.inp", "-i", "1", "-n", "1"]),
                  ("inspect", ["bad.inp"]), ("info", ["bad.inp"]),
                  ("export", ["bad.inp", "--mtx", "x"]), ("simulate", ["bad.inp"]),
                  ("linearize", ["bad.inp"])]:
    r = run([cmd, "--json"] + args)
    if r.returncode != 1 or r.stdout or not r.stderr.strip():
        fails.append(f"{cmd} --json on bad input: exit {r.returncode}, stdout "
                     f"{r.stdout[:200]!r}, stderr {r.stderr[:200]!r}")

for f in fails:
    print("FAIL:", f)
print(f"cli_output: {len(cases)} commands, {len(fails)} failed")
sys.exit(1 if fails else 0)
