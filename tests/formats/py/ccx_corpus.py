"""The CalculiX test suite as a conformance corpus for flexcms's deck reader.

Every deck of CORPUS (Debian calculix-ccx-test: examples/test/*.inp[.gz],
references NAME.dat.ref[.gz]) whose first step is a *FREQUENCY, or whose
*STATIC steps come before a *STEP, PERTURBATION *FREQUENCY (modes about
a preload; the reference's first eigenvalues are that step's; skipped when
the reference has none) is copied,
decompressed, into OUTDIR and run through `flexcms modes --strict --json
-n N`, N the number of eigenvalues of the reference's first EIGENVALUE
OUTPUT (--strict: an element type that flexcms would read with another
formulation than the deck names is refused, not warned about).
Each deck then
  match    every frequency within 1e-5 of the reference (relative; modes
           below 1e-4 of the highest frequency in both codes are rigid-body
           modes, round-off in both, and agree; flexcms must count as many
           rigid-body modes as there are such); decks with shells or beams,
           which CalculiX expands into C3D20R bricks, within 2% (the largest
           difference is printed);
  refused  flexcms exits non-zero with a one-line "not supported" error
           naming the keyword or element it does not read;
  differ   anything else: other frequencies, a missing or extra mode, a
           crash, an error that is not a refusal (valid syntax rejected).
One line per deck, then "N match, N differ, N refused".  Exit status 1 when
a deck differs or fewer than --min-match decks match.
Usage: ccx_corpus.py FLEXCMS CORPUS OUTDIR [--min-match N] [DECK...]
"""
import gzip
import json
import os
import re
import shutil
import subprocess
import sys

TOL, TOL_EXPANDED, RIGID_FLOOR = 1e-5, 2e-2, 1e-4


def read_text(path):
    """Text of path or path.gz; None when neither exists."""
    for p, opener in ((path, open), (path + ".gz", gzip.open)):
        if os.path.exists(p):
            with opener(p, "rt", errors="replace") as f:
                return f.read()
    return None


PROCEDURES = ("STATIC", "FREQUENCY", "BUCKLE", "DYNAMIC", "HEAT TRANSFER", "COUPLED",
              "VISCO", "UNCOUPLED", "MODAL DYNAMIC", "STEADY STATE", "COMPLEX FREQUENCY",
              "GREEN", "SENSITIVITY", "ELECTROMAGNETICS", "CFD", "SUBSTRUCTURE",
              "NO ANALYSIS")


def keyword(line):
    """Upper-case keyword name of a keyword line ('' for data, comments)."""
    s = line.strip()
    if not s.startswith("*") or s.startswith("**"):
        return ""
    return " ".join(s[1:].split(",")[0].upper().split())


def procedures(text):
    """(procedure keyword, *STEP has PERTURBATION) of each step, in order."""
    out, step = [], None
    for line in text.splitlines():
        k = keyword(line)
        if k == "STEP":
            step = "PERTURBATION" in line.upper()
        elif step is not None and k.startswith(PROCEDURES):
            out.append((k, step))
            step = None
    return out


def selected(text):
    """0: not a frequency deck; 1: its first step is a *FREQUENCY; 2: *STATIC
    steps, then a *STEP, PERTURBATION *FREQUENCY (modes about a preload)."""
    procs = procedures(text)
    if procs and procs[0][0].startswith("FREQUENCY"):
        return 1
    k = 0
    while k < len(procs) and procs[k][0].startswith("STATIC"):
        k += 1
    return 2 if k and k < len(procs) and procs[k][0].startswith("FREQUENCY") and \
        procs[k][1] else 0


def number(s):
    try:
        float(s)
        return True
    except ValueError:
        return False


def reference(text):
    """Frequencies [Hz] of the first EIGENVALUE OUTPUT block."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if "E I G E N V A L U E   O U T P U T" in line:
            freqs = []
            for row in lines[i + 1:]:
                f = row.split()
                if freqs and not f:
                    break
                if len(f) in (5, 6) and f[0].isdigit() and all(map(number, f[1:])):
                    freqs.append(float(f[-2]))      # 6: cyclic, nodal diameter first
            return freqs
    return []


def expanded(text):
    """Whether the deck has shell or beam elements (CalculiX expands them)."""
    for m in re.finditer(r"^\s*\*ELEMENT\s*,(.*)$", text, re.I | re.M):
        t = re.search(r"TYPE\s*=\s*([A-Z0-9]+)", m.group(1), re.I)
        if t and re.match(r"[SB]\d", t.group(1).upper()):     # not SPRINGA
            return True
    return False


def run(flexcms, name, deck, ref, env):
    cmd = [flexcms, "modes", "--strict", "--json", "-q", "-n", str(len(ref)), deck]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    except subprocess.TimeoutExpired:
        return "differ", "timed out after 120 s"
    err = r.stderr.strip()
    if r.returncode != 0:
        one = err.splitlines()[-1] if err else ""
        if r.returncode > 0 and len(err.splitlines()) == 1 and "not supported" in err:
            return "refused", one[one.find("not supported"):]
        return "differ", "exit %d: %s" % (r.returncode, one or "(no message)")
    try:
        doc = json.loads(r.stdout)
        got, nrigid = doc["frequencies_hz"], doc["rigid_body_modes"]
    except (ValueError, KeyError, TypeError) as e:
        return "differ", "unreadable JSON (%s)" % e
    if len(got) != len(ref):
        return "differ", "%d modes, the reference has %d" % (len(got), len(ref))
    tol = TOL_EXPANDED if expanded(read_text(deck)) else TOL
    top = max(abs(f) for f in ref)
    worst, at = 0.0, 0
    for k, (a, b) in enumerate(zip(got, ref)):
        if abs(a) < RIGID_FLOOR * top and abs(b) < RIGID_FLOOR * top:
            continue        # rigid-body modes: round-off in both codes
        d = abs(a - b) / max(abs(b), RIGID_FLOOR * top)
        if d > worst:
            worst, at = d, k
    ref_rigid = sum(1 for f in ref if abs(f) < RIGID_FLOOR * top)
    if nrigid != ref_rigid:
        return "differ", "%d rigid-body modes, the reference has %d below %.0e of its " \
            "highest frequency" % (nrigid, ref_rigid, RIGID_FLOOR)
    what = "max rel. diff %.1e (mode %d: %.7g vs %.7g Hz)" % (worst, at + 1, got[at], ref[at])
    if tol == TOL_EXPANDED:
        what += ", shells/beams against ccx's expanded bricks"
    return ("match" if worst <= tol else "differ"), what


def main(argv):
    min_match = 0
    if "--min-match" in argv:
        i = argv.index("--min-match")
        min_match = int(argv[i + 1])
        del argv[i:i + 2]
    flexcms, corpus, out = os.path.abspath(argv[1]), argv[2], argv[3]
    only = set(argv[4:])
    if not os.path.isdir(corpus):
        print("ccx_corpus: %s: no such folder (apt-get install calculix-ccx-test)" % corpus)
        return 77                                     # meson: skipped
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    names = sorted({f[:f.index(".inp")] for f in os.listdir(corpus)
                    if f.endswith((".inp", ".inp.gz"))})
    count = {"match": 0, "differ": 0, "refused": 0}
    for name in names:
        if only and name not in only:
            continue
        text = read_text(os.path.join(corpus, name + ".inp"))
        kind = selected(text)
        if not kind:
            continue
        ref = reference(read_text(os.path.join(corpus, name + ".dat.ref")) or "")
        if not ref and kind == 2:
            continue        # ccx wrote no frequencies for the perturbation step
        if not ref:
            print("%-18s differ   no eigenvalues in %s.dat.ref" % (name, name))
            count["differ"] += 1
            continue
        deck = os.path.join(out, name + ".inp")
        with open(deck, "w") as f:
            f.write(text)
        verdict, what = run(flexcms, name, deck, ref, env)
        count[verdict] += 1
        print("%-18s %-8s %s" % (name, verdict, what), flush=True)
    print("%d match, %d differ, %d refused" % (count["match"], count["differ"],
                                               count["refused"]))
    if count["differ"] or count["match"] < min_match:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
