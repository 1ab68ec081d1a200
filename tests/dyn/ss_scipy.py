"""flexcms linearize --ss read back with h5py and scipy.signal.StateSpace:

- a damped rod pendulum hanging at rest: the poles equal linearize's
  frequency and damping ratio (1e-10) and the closed form sqrt(m g a / J),
  c / (2 sqrt(m g a J)); torque -> angle is 1 / (J s^2 + c s + m g a) and a
  horizontal tip force -> tip x is L^2 / (J s^2 + c s + m g a) (1e-9);
- the seed 001 coupler body clamped to the ground at node 1 by a fixed joint,
  Rayleigh damping: every pole equals linearize's frequency (1e-7; 2e-15
  measured) and damping ratio (1e-7; 1.5e-8, from dggev on the pencil), and the tip force -> tip displacement response equals flexcms frf on
  the body file with --fix 1 and the same damping (1e-8; 1e-12 measured),
  two code paths (the mechanism's assembled equations and the body's own
  reduced matrices).

H(s) = C (s I - A)^-1 B + D is evaluated by a linear solve: scipy's freqresp
and its poles go through a transfer-function polynomial, ill-conditioned
for 26 states, so the poles are the eigenvalues of A.

Usage: ss_scipy.py FLEXCMS DATA_DIR OUTDIR"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import scipy.signal as sg

fx, data, out = (os.path.abspath(a) for a in sys.argv[1:4])
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
fails = []


def check(cond, what):
    if not cond:
        fails.append(what)
        print("FAIL:", what)


def run(args):
    r = subprocess.run([fx] + args, cwd=out, capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        sys.exit(f"flexcms {' '.join(args)}: exit {r.returncode}\n{r.stderr}")
    return r.stdout


def read_ss(path):
    with h5py.File(path, "r") as f:
        check(f.attrs["format"] == b"flexcms state-space model", "format attribute")
        A, B, C, D = (f[k][()] for k in "ABCD")
        u = [s.decode() for s in f["input_names"][()]]
        y = [s.decode() for s in f["output_names"][()]]
    return sg.StateSpace(A, B, C, D), u, y


def response(ss, iu, iy, hz):
    n = ss.A.shape[0]
    return np.array([ss.C[iy] @ np.linalg.solve(2j * np.pi * f * np.eye(n) - ss.A, ss.B[:, iu])
                     + ss.D[iy, iu] for f in hz])


def poles_vs(ss, lin, rtol):
    p = np.linalg.eigvals(ss.A)
    p = p[p.imag >= 0]
    p = p[np.argsort(np.abs(p))]
    hz = np.abs(p) / (2 * np.pi)
    zeta = -p.real / np.abs(p)
    want_hz, want_z = np.array(lin["frequencies_hz"]), np.array(lin["damping_ratios"])
    check(len(p) == len(want_hz), f"{len(p)} poles, {len(want_hz)} modes")
    if len(p) == len(want_hz):
        e_hz = np.max(np.abs(hz / want_hz - 1))
        e_z = np.max(np.abs(zeta / want_z - 1))
        print(f"poles against linearize: frequencies {e_hz:.2e}, damping ratios {e_z:.2e}")
        check(e_hz < rtol and e_z < rtol, f"poles: {hz} {zeta} against {want_hz} {want_z}")


# ---- a pendulum --------------------------------------------------------
m, a, L, g, c = 2.0, 0.35, 0.7, 9.81, 0.5
Jc = 0.08166666666666667
J = Jc + m * a * a
open(os.path.join(out, "pend.yaml"), "w").write(f"""title: "rod pendulum"
ground:
  points: {{O: [0, 0]}}
bodies:
  - {{name: rod, type: rigid, mass: {m}, com: [{a}, 0], inertia: {Jc},
     position: [0, 0], angle: -1.5707963267948966, points: {{O: [0, 0], tip: [{L}, 0]}}}}
joints:
  - {{name: pivot, type: revolute, points: [ground.O, rod.O]}}
drivers:
  - {{joint: pivot, torque: "-{c}*qd"}}
gravity: [0, -{g}]
analysis: {{type: transient, t_end: 1, step: 1.0e-3}}
""")
lin = json.loads(run(["linearize", "--json", "pend.yaml", "--ss", "pend.h5",
                      "--ss-force", "rod.tip", "--ss-point", "rod.tip"]))
ss, u, y = read_ss(os.path.join(out, "pend.h5"))
check(u == ["pivot.torque", "rod.tip.fx", "rod.tip.fy"], f"inputs {u}")
check(y == ["pivot.angle", "rod.tip.x", "rod.tip.y"], f"outputs {y}")
check(lin["state_space"]["inputs"] == u and lin["state_space"]["states"] == 2, "JSON summary")
poles_vs(ss, lin, 1e-10)
w = np.sqrt(m * g * a / J)
p = [x for x in np.linalg.eigvals(ss.A) if x.imag > 0][0]
check(abs(abs(p) / w - 1) < 1e-8, f"|pole| {abs(p)}, want {w}")
check(abs(-p.real / abs(p) / (c / (2 * np.sqrt(m * g * a * J))) - 1) < 1e-8, "damping ratio")
hz = np.array([0.05, 0.3, 0.72, 1.5, 10.0])
s = 2j * np.pi * hz
den = J * s * s + c * s + m * g * a
for iu, iy, num in ((0, 0, 1.0), (1, 1, L * L), (2, 2, 0.0)):
    h = response(ss, iu, iy, hz)
    e = np.max(np.abs(h - num / den)) / np.max(np.abs(1 / den))
    print(f"pendulum {u[iu]} -> {y[iy]}: {e:.2e} from the closed form")
    check(e < 1e-9, f"pendulum {u[iu]} -> {y[iy]}: {h} against {num / den}")

# ---- a clamped flexible body against flexcms frf -----------------------
shutil.copy(os.path.join(data, "studies", "seed001", "coupler.h5"), out)
open(os.path.join(out, "cant.yaml"), "w").write("""title: "seed 001 coupler clamped at node 1"
ground:
  points: {O: [0, 0]}
bodies:
  - {name: coupler, type: flexible, file: coupler.h5, reference: clamped, nodes: [1],
     modes: physical, damping: {alpha: 3.0, beta: 2.0e-6}, position: [0, 0], angle: 0,
     points: {A: 1, B: 21}}
joints:
  - {name: clamp, type: fixed, points: [ground.O, coupler.A]}
analysis: {type: transient, t_end: 0.01, step: 1.0e-4}
""")
lin = json.loads(run(["linearize", "--json", "cant.yaml", "--ss", "cant.h5",
                      "--ss-force", "coupler.B", "--ss-point", "coupler.B"]))
ss, u, y = read_ss(os.path.join(out, "cant.h5"))
check(u == ["coupler.B.fx", "coupler.B.fy"] and y == ["coupler.B.x", "coupler.B.y"],
      f"{u} {y}")
check(ss.A.shape == (26, 26), f"A {ss.A.shape}: 13 elastic coordinates")
poles_vs(ss, lin, 1e-7)   # 2e-15 and 1.5e-8 measured
fr = json.loads(run(["frf", "coupler.h5", "--fix", "1", "--input", "21:UY", "--output",
                     "21:UY", "--band", "10:3000", "--points", "60",
                     "--damping", "rayleigh=3,2e-6", "--json"]))
hz = np.array(fr["frequencies_hz"])
hf = np.array(fr["outputs"][0]["re"]) + 1j * np.array(fr["outputs"][0]["im"])
h = response(ss, 1, 1, hz)
e = np.max(np.abs(h - hf) / np.abs(hf))
print(f"clamped coupler: state space against frf, 10-3000 Hz: {e:.2e}")
check(e < 1e-8, f"state space against frf: {e}")

# errors: a point the study does not have (exit 1, named, no file), and
# --ss-force without --ss (exit 2)
r = subprocess.run([fx, "linearize", "cant.yaml", "--ss", "bad.h5", "--ss-point", "coupler.C"],
                   cwd=out, capture_output=True, text=True, timeout=60)
check(r.returncode == 1 and "'coupler.C'" in r.stderr and r.stdout == "" and
      not os.path.exists(os.path.join(out, "bad.h5")), f"unknown point: {r.returncode} {r.stderr}")
r = subprocess.run([fx, "linearize", "cant.yaml", "--ss-force", "coupler.B"], cwd=out,
                   capture_output=True, text=True, timeout=60)
check(r.returncode == 2 and "--ss" in r.stderr, f"--ss-force alone: {r.returncode} {r.stderr}")

print("ss_scipy:", len(fails), "failed")
sys.exit(1 if fails else 0)
