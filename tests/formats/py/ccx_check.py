"""flexcms against CalculiX 2.20 on small solid cantilevers (tet10, hex20,
hex8, hex8 with incompatible modes), meshed by gmsh.

For each mesh, ccx runs the deck twice: *FREQUENCY with SOLVER=MATRIXSTORAGE
(writes K, M and the DOF map: the import under test) and a plain *FREQUENCY
(its eigenvalues, 7 digits in the .dat file).  ccx_compare assembles the
deck with flexcms and imports ccx's matrices; then
  - the dense eigenvalues of the imported matrices equal ccx's own (import);
  - hex20 (C3D20, 3x3x3 Gauss in both codes): K and M equal flexcms's entry
    by entry and the eigenvalues agree to the 7 digits ccx prints;
  - tet10 (C3D10): K equals flexcms's entry by entry, but ccx integrates
    the C3D10 mass with a rule that is not exact for it (M differs by tens
    of percent entry-wise), so the eigenvalues agree to 1e-4 only;
  - hex8 (C3D8, 2x2x2 Gauss in both codes): as hex20;
  - hex8i (C3D8I): ccx adds the incompatible modes to the system as
    internal DOFs *with mass* (its mass over the UX DOFs is ten times
    the body's), flexcms condenses them statically (massless): different
    formulations; measured 0.4% on the first bending pair, 5.5% on the
    third mode; the first two are asserted within 1%.
The same is then done the way a user would: `flexcms assemble --mtx` and
`flexcms modes` (sparse shift-invert Lanczos) on flexcms's matrices and on
ccx's imported ones.
Usage: ccx_check.py GMSH CCX CCX_COMPARE FLEXCMS OUTDIR
"""
import json
import os
import re
import shutil
import subprocess
import sys

gmsh, ccx, compare, flexcms, out = sys.argv[1:6]
compare, flexcms = os.path.abspath(compare), os.path.abspath(flexcms)
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
os.chdir(out)
env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
fails = 0
NEV = 6
L, B, H, E, NU, RHO = 1.0, 0.2, 0.1, 210e9, 0.3, 7850.0


def check(cond, what):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        fails += 1


GEO = """SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, %g, %g, %g};
Physical Volume("solid") = {1};
%s
"""
HEX = """Transfinite Curve{:} = 3; Transfinite Curve{9:12} = 7;
Transfinite Surface{:}; Recombine Surface{:}; Transfinite Volume{1};
Mesh.SecondOrderIncomplete = 1;"""


def deck(name, order, extra, etype_ccx):
    with open(name + ".geo", "w") as f:
        f.write(GEO % (L, B, H, extra))
    subprocess.run([gmsh, "-3", "-order", str(order), "-format", "inp", name + ".geo",
                    "-o", name + "_mesh.inp"], check=True, capture_output=True)
    lines = open(name + "_mesh.inp").read().splitlines()
    nodes, kw = {}, None
    for l in lines:
        if l.startswith("*"):
            kw = l.split(",")[0].strip().upper()
            continue
        if kw == "*NODE":
            f = [float(v) for v in l.split(",")]
            nodes[int(f[0])] = f[1:]
    fixed = [n for n, x in nodes.items() if abs(x[0]) < 1e-12]
    model = ["*NSET, NSET=FIXED"] + [", ".join(str(n) for n in fixed[i:i + 8])
                                      for i in range(0, len(fixed), 8)]
    model += ["*MATERIAL, NAME=STEEL", "*ELASTIC", "%r, %r" % (E, NU), "*DENSITY", "%r" % RHO,
              "*SOLID SECTION, ELSET=solid, MATERIAL=STEEL", "*BOUNDARY", "FIXED, 1, 3"]
    text = "\n".join(lines + model) + "\n"
    if etype_ccx:
        text = text.replace("type=C3D8,", "type=%s," % etype_ccx)
    for job, step in (("store", "*FREQUENCY, SOLVER=MATRIXSTORAGE"), ("freq", "*FREQUENCY")):
        with open("%s_%s.inp" % (name, job), "w") as f:
            f.write(text + "*STEP\n%s\n%d\n*END STEP\n" % (step, NEV))
        r = subprocess.run([ccx, "%s_%s" % (name, job)], capture_output=True, text=True, env=env)
        check(r.returncode == 0 and "Job finished" in r.stdout, "%s: ccx %s runs" % (name, job))
    dat = open(name + "_freq.dat").read()
    lam = [float(m.group(1)) for m in re.finditer(r"^\s+\d+\s+(\S+)\s+\S+\s+\S+\s+\S+\s*$",
                                                  dat, re.M)][:NEV]
    return name + "_store.inp", name + "_store.sti", lam


for name, order, extra, etype, tol_flex in (
        ("tet10", 2, "Mesh.CharacteristicLengthMax = 0.1;", None, 1e-4),
        ("hex20", 2, HEX, None, 1e-6),
        ("hex8", 1, HEX, None, 1e-6),
        ("hex8i", 1, HEX, "C3D8I", None)):
    inp, sti, lam_ccx = deck(name, order, extra, etype)
    r = subprocess.run([compare, inp, sti, str(NEV), name + "_ccx_mtx"], capture_output=True,
                       text=True)
    check(r.returncode == 0, "%s: ccx_compare %s" % (name, r.stderr.strip()))
    if r.returncode:
        continue
    res = {l.split()[0]: l.split()[1:] for l in r.stdout.splitlines()}
    lam_f = [float(v) for v in res["flexcms"]]
    mass = [float(v) for v in res["mass"]]
    print("%s: %s DOFs; matrices differ by %s (K, M relative to max)" %
          (name, res["dofs"], " ".join(res["matrix_diff"])))
    print("  mass over the free DOFs: flexcms %.12g, ccx %.12g" % (mass[0], mass[1]))
    check(len(lam_ccx) == NEV, "%s: %d ccx eigenvalues read" % (name, len(lam_ccx)))
    if "ccx_matrices" in res:
        lam_m = [float(v) for v in res["ccx_matrices"]]
        imp = max(abs(a / b - 1) for a, b in zip(lam_m, lam_ccx))
        print("  imported matrices vs ccx eigenvalues: max rel. diff %.2e" % imp)
        check(imp < 1e-6, "%s: imported K, M give ccx's eigenvalues (7-digit .dat)" % name)
    fl = max(abs(a / b - 1) for a, b in zip(lam_f, lam_ccx))
    print("  flexcms vs ccx eigenvalues:         max rel. diff %.2e" % fl)
    print("  flexcms:", " ".join("%.7e" % v for v in lam_f))
    print("  ccx:    ", " ".join("%.7e" % v for v in lam_ccx))
    if name == "hex8i":
        d2 = max(abs(a / b - 1) for a, b in zip(lam_f[:2], lam_ccx[:2]))
        check(d2 < 1e-2, "hex8i: first bending pair within 1%% of ccx's C3D8I (%.2e)" % d2)
    if tol_flex:
        check(fl < tol_flex, "%s: flexcms's frequencies agree with ccx's to %g" % (name, tol_flex))
    dk, dm = res["matrix_diff"] if res["matrix_diff"][0] != "none" else (None, None)
    if name in ("hex20", "hex8"):
        check(dk is not None and float(dk) < 1e-12 and float(dm) < 1e-12,
              "%s: K and M equal ccx's entry by entry" % name)
        check(abs(mass[0] - mass[1]) < 1e-12 * mass[0], "%s: the same mass" % name)
    if name == "tet10":
        check(dk is not None and float(dk) < 1e-12, "tet10: K equals ccx's entry by entry")
    if name == "hex8i":
        continue
    # The user's path: flexcms assemble --mtx, then flexcms modes.
    lam = {}
    a = subprocess.run([flexcms, "assemble", "-q", inp, "--mtx", name + "_flex_mtx"],
                       capture_output=True, text=True)
    check(a.returncode == 0, "%s: flexcms assemble --mtx" % name)
    for which in ("flex", "ccx"):
        r = subprocess.run([flexcms, "modes", "-n", str(NEV), "--json", name + "_%s_mtx" % which],
                           capture_output=True, text=True, env=env)
        check(r.returncode == 0, "%s: flexcms modes on the %s matrices %s" % (name, which, r.stderr))
        if r.returncode == 0:
            j = json.loads(r.stdout)
            lam[which] = j["eigenvalues"]
            check(j["certified"], "%s: %s modes certified by the Sturm count" % (name, which))
    if len(lam) == 2:
        dc = max(abs(x / y - 1) for x, y in zip(lam["ccx"], lam_ccx))
        df = max(abs(x / y - 1) for x, y in zip(lam["flex"], lam_ccx))
        dd = max(abs(x / y - 1) for x, y in zip(lam["flex"], lam_f))
        print("  flexcms modes: ccx's matrices vs ccx %.2e, flexcms's vs ccx %.2e, "
              "sparse vs dense solve %.2e" % (dc, df, dd))
        check(dc < 1e-6, "%s: flexcms modes of ccx's K, M give ccx's frequencies" % name)
        check(df < tol_flex, "%s: flexcms assemble + modes agree with ccx to %g" % (name, tol_flex))
        check(dd < 1e-8, "%s: the sparse eigensolver agrees with dense LAPACK" % name)
print("ccx_check: %d failed" % fails)
sys.exit(1 if fails else 0)
