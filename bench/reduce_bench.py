"""Driver of bench/reduce.sh: flexcms reduce on link decks of growing size
(phases, peak memory), and side by side with reduce_scipy.py on the same K
and M at about 200k DOFs.  Medians over REPEAT runs; uptime with every
figure (other work on the machine makes them provisional).
Usage: reduce_bench.py FLEXCMS WORKDIR KIND REPEAT
Environment: BENCH_SIZES (indices into the sizes, default 0,1,2) and
BENCH_THREADS (OpenBLAS thread counts to compare, default 1,2).
"""
import json
import os
import statistics
import subprocess
import sys

fx, work, kind, repeat = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
here = os.path.dirname(os.path.abspath(__file__))
py = "/usr/bin/python3"
os.makedirs(work, exist_ok=True)
PHASES = ["ordering", "factorization", "constraint modes", "eigensolve", "projection",
          "checks", "field mass"]
# (nx, ny, nz) giving about 50k, 200k and 1M DOFs.
SIZES = {"S4": [(416, 20, 0), (833, 40, 0), (1666, 100, 0)],
         "C3D8": [(400, 13, 2), (800, 27, 2), (1000, 82, 3)]}[kind]


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def run_json(cmd, env=None):
    e = dict(os.environ, **(env or {}))
    p = subprocess.run(cmd, capture_output=True, text=True, env=e)
    if p.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{p.stderr}")
    return json.loads(p.stdout)


def median_phases(runs):
    keys = set().union(*(r["timings_s"].keys() for r in runs))
    return {k: statistics.median(r["timings_s"].get(k, 0.0) for r in runs) for k in keys}


def core(t):
    return sum(t.get(k, 0.0) for k in PHASES)


print("machine:", subprocess.run(["sh", "-c", "nproc; grep -m1 'model name' /proc/cpuinfo; "
                                  "free -g | sed -n 2p"], capture_output=True,
                                 text=True).stdout.replace("\n", " | "))
print(f"element {kind}, 30 fixed-interface modes, two 6-DOF joint interfaces, "
      f"median of {repeat} runs\n")
rows = []
pick = [int(x) for x in os.environ.get("BENCH_SIZES", "0,1,2").split(",")]
for (nx, ny, nz) in [SIZES[k] for k in pick]:
    deck = os.path.join(work, f"link_{kind}_{nx}x{ny}x{nz}.inp")
    if not os.path.exists(deck):
        args = [py, os.path.join(here, "reduce_gen.py"), kind, str(nx), str(ny)]
        subprocess.run(args + ([str(nz)] if nz else []) + [deck], check=True)
    runs = []
    for r in range(repeat):
        runs.append(run_json([fx, "reduce", "-q", "--json", deck, "-i", "JA,JB", "-n", "30",
                              "-o", os.path.join(work, "body.h5")]))
    t = median_phases(runs)
    rss = max(r["peak_rss_bytes"] for r in runs) / 2**30
    n = runs[0]["ndof_full"]
    rows.append((n, t, rss))
    print(f"{n:>9} DOFs: model {t.get('model', 0):6.2f} s, reduction {core(t):6.2f} s "
          f"(" + ", ".join(f"{k} {t.get(k, 0):.2f}" for k in PHASES) + f"), peak {rss:.2f} GiB"
          f"   [{uptime()}]")
if len(rows) > 1:
    print("\ngrowth from the smallest to the largest (time ratio / DOF ratio):")
    (n0, t0, _), (n1, t1, _) = rows[0], rows[-1]
    for k in PHASES:
        if t0.get(k, 0) > 0:
            print(f"  {k:17s} x{t1.get(k, 0) / t0[k]:7.1f} for x{n1 / n0:.1f} DOFs")

# Side by side with SciPy at about 200k DOFs, same K and M.
nx, ny, nz = SIZES[1]
deck = os.path.join(work, f"link_{kind}_{nx}x{ny}x{nz}.inp")
mtx = os.path.join(work, f"mtx_{kind}_{nx}x{ny}x{nz}")
if not os.path.exists(os.path.join(mtx, "dofs.txt")):
    subprocess.run([fx, "assemble", "-q", deck, "--mtx", mtx], check=True,
                   stdout=subprocess.DEVNULL)
last = (nx + 1) * (ny + 1) * (nz + 1)
print(f"\nside by side on the same K, M ({mtx}):")
for threads in os.environ.get("BENCH_THREADS", "1,2").split(","):
    env = {"OPENBLAS_NUM_THREADS": threads}
    fr = [run_json([fx, "reduce", "-q", "--json", mtx, "-i", f"{last + 1},{last + 2}", "-n",
                    "30", "-o", os.path.join(work, "body_mtx.h5")], env) for _ in range(repeat)]
    sr = [run_json([py, os.path.join(here, "reduce_scipy.py"), mtx, str(last + 1),
                    str(last + 2), "30"], env) for _ in range(repeat)]
    tf, ts = median_phases(fr), median_phases(sr)
    cf, cs = core(tf), core(ts)
    df = max(abs(a - b) / b for a, b in zip(fr[0]["freq_hz"], sr[0]["freq_hz"]))
    print(f"  OPENBLAS_NUM_THREADS={threads}: flexcms {cf:.2f} s, SciPy {cs:.2f} s, "
          f"speed-up x{cs / cf:.1f}; max frequency difference {df:.1e}   [{uptime()}]")
    for k in PHASES[1:5]:
        print(f"    {k:17s} flexcms {tf.get(k, 0) + (tf.get('ordering', 0) if k == 'factorization' else 0):7.2f} s"
              f"   SciPy {ts.get(k, 0):7.2f} s")
