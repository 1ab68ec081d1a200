"""flexcms modes about a preloaded state against CalculiX on the same deck.

A clamped steel bar of 20 x 2 x 2 C3D8 bricks (1 x 0.05 x 0.05 m), an
axial force P at its free end (the consistent nodal forces of a uniform
traction on the end face: corners 1/16, edges 1/8, centre 1/4), a *STATIC
step, then *STEP, PERTURBATION with *FREQUENCY: the modes about the
preload, K + K_sigma.  Cases: compression P = -0.5 P_E and tension P =
+0.5 P_E, P_E = pi^2 E I / (4 L^2) the Euler load of the cantilever.
Checked:
- compression lowers and tension raises the first bending pair (50.198 Hz
  unloaded, 41.028 and 57.607 Hz; the closed-form checks of K + K_sigma
  are tests/fe test_fe_prestress and test_fe_geom);
- against ccx 2.20 on the same deck (written here, run when ccx is
  installed): the first 6 frequencies; CalculiX takes the perturbation
  stiffness about the deformed configuration (its initial-displacement
  stiffness, terms of the order of the static strain, here P / EA =
  2.6e-4), flexcms about the undeformed one: asserted within 2e-3,
  measured 1.1e-4 (compression, flexcms lower) and 7.2e-5 (tension,
  flexcms higher).
Usage: ccx_prestress.py FLEXCMS WORKDIR [CCX]"""
import json, math, os, re, shutil, subprocess, sys

fx, work = sys.argv[1:3]
ccx = sys.argv[3] if len(sys.argv) > 3 else None
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
fails = 0
E, NU, RHO, L, B = 2.1e11, 0.3, 7800.0, 1.0, 0.05
PE = math.pi ** 2 * E * B ** 4 / 12 / (4 * L * L)


def check(cond, what):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    fails += not cond


nx, ny, nz = 20, 2, 2


def nid(i, j, k):
    return 1 + i + (nx + 1) * (j + (ny + 1) * k)


def deck(P):
    lines = ["*NODE, NSET=NALL"]
    for k in range(nz + 1):
        for j in range(ny + 1):
            for i in range(nx + 1):
                lines.append("%d, %.10g, %.10g, %.10g" % (nid(i, j, k), L * i / nx,
                                                           B * j / ny, B * k / nz))
    lines.append("*ELEMENT, TYPE=C3D8, ELSET=EALL")
    e = 1
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                n = [nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j + 1, k), nid(i, j + 1, k),
                     nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1),
                     nid(i, j + 1, k + 1)]
                lines.append("%d, %s" % (e, ", ".join(map(str, n))))
                e += 1
    lines.append("*NSET, NSET=ROOT")
    lines += ["%d," % nid(0, j, k) for k in range(nz + 1) for j in range(ny + 1)]
    lines += ["*BOUNDARY", "ROOT, 1, 3", "*MATERIAL, NAME=STEEL", "*ELASTIC",
              "%g, %g" % (E, NU), "*DENSITY", "%g" % RHO,
              "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL", "*STEP", "*STATIC"]
    if P:
        lines.append("*CLOAD")
        for k in range(nz + 1):
            for j in range(ny + 1):
                w = (0.5 if j in (0, ny) else 1.0) * (0.5 if k in (0, nz) else 1.0) / 4
                lines.append("%d, 1, %.12g" % (nid(nx, j, k), w * P))
    lines += ["*END STEP", "*STEP, PERTURBATION", "*FREQUENCY", "6", "*END STEP"]
    return "\n".join(lines) + "\n"


def flexcms(name, P, extra=()):
    path = os.path.join(work, name + ".inp")
    with open(path, "w") as f:
        f.write(deck(P))
    r = subprocess.run([fx, "modes", "--json", "-q", "-n", "6", path] + list(extra),
                       capture_output=True, text=True)
    if r.returncode:
        print(r.stderr)
        return None
    return json.loads(r.stdout)["frequencies_hz"]


def ccx_freqs(name):
    r = subprocess.run([ccx, name], cwd=work, capture_output=True, text=True)
    txt = open(os.path.join(work, name + ".dat")).read() if r.returncode == 0 else ""
    out = []
    for line in txt.split("E I G E N V A L U E   O U T P U T")[-1].splitlines():
        f = line.split()
        if len(f) == 5 and f[0].isdigit():
            out.append(float(f[3]))
    return out


f0 = flexcms("free", 0)
fc = flexcms("compressed", -0.5 * PE)
ft = flexcms("tension", 0.5 * PE)
check(f0 and fc and ft and len(fc) == 6, "flexcms modes on the three decks")
if f0 and fc and ft:
    print("first bending pair: unloaded %.6f Hz, compressed %.6f Hz, tension %.6f Hz" %
          (f0[0], fc[0], ft[0]))
    check(fc[0] < f0[0] < ft[0], "compression lowers, tension raises the first frequency")
if ccx and shutil.which(ccx) and fc and ft:
    for name, mine in (("compressed", fc), ("tension", ft)):
        ref = ccx_freqs(name)
        if len(ref) != 6:
            check(False, "ccx %s: 6 frequencies" % name)
            continue
        d = max(abs(a / b - 1) for a, b in zip(mine, ref))
        print("%s: flexcms %s\n           ccx %s" % (name, " ".join("%.6f" % v for v in mine),
                                                    " ".join("%.6f" % v for v in ref)))
        check(d < 2e-3, "%s: the 6 frequencies within 2e-3 of ccx's (largest %.2e)" %
              (name, d))
sys.exit(1 if fails else 0)
