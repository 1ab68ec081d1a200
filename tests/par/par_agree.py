"""--engine slepc (PETSc/SLEPc/MUMPS on 2 MPI ranks) against the serial
CHOLMOD path, on the bundled links and generated S8 shell boxes (13k DOFs
clamped for modes, 3k free for reduce; the 200k box is in bench/par.sh):

- flexcms modes: the same frequencies to 1e-9 (relative; the seed 001 strip
  1e-8, see below; rigid-body modes: both eigenvalues at round-off, below
  1e-6 of the first elastic one), the
  same rigid-body count, both certified (the serial path of a small model by
  its dense complete spectrum, the engine by a parallel Sturm count), the
  same Sturm count where both counted;
- flexcms reduce: the same reduced body to 1e-9 (each array relative to its
  largest entry; the strip 1e-8; the checks, round-off, to 1e-8), after aligning the sign of each fixed-interface mode (a
  mode's sign is arbitrary; these links have no repeated frequency);
- a failing run ends every rank with its message, never hangs: a bad file
  (rank 0), an interface that leaves K_ii singular (all ranks), and rank 1
  alone out of memory (FLEXCMS_PAR_FAIL_RANK=1 fails its allocations).

Usage: par_agree.py FLEXCMS MPIRUN DATA_DIR TESTDATA_DIR BOX_DECK_PY OUTDIR"""
import json
import os
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

fx, mpirun, data, tdata, box_py, out = (os.path.abspath(a) for a in sys.argv[1:7])
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OMPI_MCA_mpi_yield_when_idle="1",
           OPENBLAS_NUM_THREADS="1")
MPI = [mpirun, "-np", "2", "--oversubscribe"]
TIMEOUT = 120      # a hang fails here instead of running forever
fails = []
times = []


def run(cmd, want=0):
    t0 = time.time()
    try:
        p = subprocess.run(cmd, cwd=out, env=env, capture_output=True, text=True,
                           timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        fails.append("hung (over %d s): %s" % (TIMEOUT, " ".join(cmd)))
        return None
    if (p.returncode == 0) != (want == 0):
        fails.append("exit %d, want %s: %s\n%s" % (p.returncode, "0" if want == 0 else
                                                    "non-zero", " ".join(cmd), p.stderr))
        return None
    times.append((time.time() - t0, " ".join(os.path.basename(c) for c in cmd[:8])))
    return p


def modes(model, extra, what, tol=1e-9):
    base = [model, "-n", "10", "--json"] + extra
    s = run([fx, "modes"] + base)
    p = run(MPI + [fx, "modes"] + base + ["--engine", "slepc"])
    if not s or not p:
        return
    a, b = json.loads(s.stdout), json.loads(p.stdout)
    fa, fb = np.array(a["frequencies_hz"]), np.array(b["frequencies_hz"])
    nr = a["rigid_body_modes"]
    if nr != b["rigid_body_modes"]:
        fails.append("%s: %d rigid-body modes serial, %d slepc" % (what, nr,
                                                                    b["rigid_body_modes"]))
    if "SLEPc" not in b["method"]:
        fails.append("%s: method '%s' is not SLEPc's" % (what, b["method"]))
    el = np.abs(fa[nr:] - fb[nr:]) / fa[nr:]
    la, lb = np.array(a["eigenvalues"]), np.array(b["eigenvalues"])
    # rigid: both at round-off, far below the first elastic eigenvalue
    rig = np.maximum(np.abs(la[:nr]), np.abs(lb[:nr])) / la[nr] if nr < len(la) \
        else np.zeros(0)
    print("%-28s modes: %d DOFs, %d rigid, max rel. difference %.1e (elastic), %.1e "
          "(|rigid eigenvalues| / first elastic); certified %s / %s" %
          (what, a["dofs"], nr, el.max(initial=0), rig.max(initial=0), a["certified"],
           b["certified"]))
    if el.max(initial=0) > tol or rig.max(initial=0) > 1e-6:
        fails.append("%s: frequencies differ by %.2e (elastic) %.2e (rigid)" %
                     (what, el.max(initial=0), rig.max(initial=0)))
    if not (a["certified"] and b["certified"]) or \
            a.get("sturm_count", b["sturm_count"]) != b["sturm_count"]:
        fails.append("%s: certification %s/%s, Sturm counts %s/%s" %
                     (what, a["certified"], b["certified"], a.get("sturm_count"),
                      b.get("sturm_count")))


def datasets(g, pre=""):
    for k in g:
        o = g[k]
        if isinstance(o, h5py.Dataset):
            yield pre + k
        else:
            yield from datasets(o, pre + k + "/")


# Arrays of the body whose last axis (and for K, M, S the last two) runs
# over the reduced coordinates [u_b; eta].
COORD_LAST = {"K": 2, "M": 2, "inertia/S": 2, "inertia/Ct": 1, "inertia/Cr": 1,
              "inertia/sx": 1, "geometric/Kw": 2, "geometric/Kb": 2}


def reduce(model, iface, nm, what, tol=1e-9):
    base = [model, "-i", iface, "-n", str(nm)]
    s = run([fx, "reduce"] + base + ["-o", what + "-serial.h5"])
    p = run(MPI + [fx, "reduce"] + base + ["-o", what + "-slepc.h5", "--engine", "slepc"])
    if not s or not p:
        return
    a = h5py.File(os.path.join(out, what + "-serial.h5"), "r")
    b = h5py.File(os.path.join(out, what + "-slepc.h5"), "r")
    K = np.array(a["K"])
    n = K.shape[0]
    nb = n - nm
    # the sign of each mode: the one that makes its column of M (the
    # interface rows) and of Ct, Cr agree best
    sa = np.concatenate([np.array(a["M"])[:nb, :], np.array(a["inertia/Ct"]),
                         np.array(a["inertia/Cr"])])
    sb = np.concatenate([np.array(b["M"])[:nb, :], np.array(b["inertia/Ct"]),
                         np.array(b["inertia/Cr"])])
    d = np.where(np.sum(sa * sb, axis=0) < 0, -1.0, 1.0)
    d[:nb] = 1.0
    worst, where = 0.0, ""
    for k in datasets(a):
        if k.startswith("checks/") or k not in b:
            continue
        x, y = np.array(a[k]), np.array(b[k])
        if x.dtype.kind != "f" or x.size == 0:
            continue
        nax = COORD_LAST.get(k, 0)
        for ax in range(1, nax + 1):
            shape = [1] * y.ndim
            shape[-ax] = n
            y = y * d.reshape(shape)
        rel = np.max(np.abs(x - y)) / max(np.max(np.abs(x)), 1e-300)
        if rel > worst:
            worst, where = rel, k
    # the checks are round-off: the same to 1e-8 absolute
    chk = max(abs(float(np.array(a["checks/" + c])) - float(np.array(b["checks/" + c])))
              for c in a["checks"] if not np.isnan(np.array(a["checks/" + c])))
    print("%-28s reduce: to %d coordinates, max rel. difference %.1e (%s), checks %.1e" %
          (what, n, worst, where, chk))
    if worst > tol or chk > 1e-8:
        fails.append("%s: bodies differ by %.2e in %s, checks by %.2e" % (what, worst, where,
                                                                         chk))


coupler = os.path.join(data, "studies", "seed001", "coupler.inp")
strip = os.path.join(data, "studies", "seed001", "strip.inp")
bar = os.path.join(tdata, "bar_rbe3.inp")
beam_free = os.path.join(tdata, "beam_free.inp")
for h in ("20", "40"):
    subprocess.run(["/usr/bin/python3", box_py, h, os.path.join(out, "box%s.inp" % h)],
                   check=True, capture_output=True)
# the coarser box free: its clamped ring becomes the interface
with open(os.path.join(out, "box40.inp")) as f:
    deck = f.read()
with open(os.path.join(out, "box40_free.inp"), "w") as f:
    f.write(deck.replace("*BOUNDARY\nCLAMP, 1, 6\n", ""))

modes(coupler, [], "seed001 coupler (beams)")
# The strip (1.6 mm deep, 280 mm long, plane stress) is at the round-off
# floor of both paths: their residuals are 1e-8 (serial and SLEPc), and the
# serial path alone moves its frequencies by 4.9e-10 between --tol 1e-10
# and 1e-13: 1e-8 here.
modes(strip, [], "seed001 strip (CPS4I)", tol=1e-8)
modes(beam_free, [], "free beam (B21)")
modes(os.path.join(out, "box20.inp"), [], "box 20 mm, clamped (S8)")
reduce(coupler, "A,B", 8, "coupler")
reduce(strip, "END_A,END_B", 8, "strip", tol=1e-8)
reduce(bar, "JA,JB", 6, "bar_rbe3")
reduce(os.path.join(out, "box40_free.inp"), "CLAMP", 10, "box 40 mm, free")

# Failures end the run with the message.
p = run(MPI + [fx, "modes", os.path.join(out, "missing.inp"), "--engine", "slepc"], want=1)
if p and "missing.inp" not in p.stderr:
    fails.append("bad file: the message does not name it:\n" + p.stderr)
p = run(MPI + [fx, "reduce", beam_free, "-i", "TIP:1", "-n", "2", "-o", "x.h5", "--engine",
               "slepc"], want=1)
if p and "K_ii" not in p.stderr:
    fails.append("singular K_ii: no message naming it:\n" + p.stderr)
if os.path.exists(os.path.join(out, "x.h5")):
    fails.append("singular K_ii: a body file was written")
p = run(MPI + ["-x", "FLEXCMS_PAR_FAIL_RANK=1", fx, "modes", coupler, "-n", "4",
               "--engine", "slepc"], want=1)
if p and "rank 1 of 2: out of memory" not in p.stderr:
    fails.append("failing rank 1: its message is missing:\n" + p.stderr)
print("failures: bad file, singular K_ii, rank 1 out of memory: each ended the run "
      "with its message")

print("slowest runs: " + "; ".join("%.1f s %s" % t for t in sorted(times)[::-1][:4]))
for f in fails:
    print("FAIL:", f)
print("par_agree: %d failed" % len(fails))
sys.exit(1 if fails else 0)
