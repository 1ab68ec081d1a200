"""The bundled studies of data/studies run end to end through `flexcms run`
on coarse meshes; their reports have the expected sections, and the numbers
match independent references: the mass of each link from its drawing (hand
formulas below), the reduced body's mass equal to the assembled one, and the
reduction's own invariants.

Usage: bundled.py FLEXCMS GMSH STUDIES_DIR OUTDIR"""
import json
import math
import os
import shutil
import subprocess
import sys

fx, gmsh, studies, out = sys.argv[1:5]
shutil.rmtree(out, ignore_errors=True)   # every stage runs afresh
fails = 0


def check(cond, what):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    fails += not cond


def run(study, *extra):
    d = os.path.join(out, study)
    r = subprocess.run([fx, "run", os.path.join(studies, study, "pipeline.yaml"), "-o", d,
                        "--gmsh", gmsh, *extra], capture_output=True, text=True)
    check(r.returncode == 0, "%s: flexcms run exits 0 (%s)" % (study, r.stderr.strip()))
    check("report: %s/report.md" % d in r.stdout, "%s: prints where the report is" % study)
    return d


def results(d):
    with open(os.path.join(d, "results.json")) as f:
        return json.load(f)["stages"]


def sections(d, names):
    text = open(os.path.join(d, "report.md")).read()
    for s in names:
        check(s in text, "%s: report has '%s'" % (os.path.basename(d), s))


def near(got, want, rtol, what):
    err = abs(got - want) / abs(want)
    check(err <= rtol, "%s: %.9g, reference %.9g, rel %.1e <= %.0e" % (what, got, want, err, rtol))


def body_checks(st, mass, study):
    red = st["reduce"]["output"]["checks"]
    near(st["info"]["output"]["mass"], mass, 1e-10, study + " reduced body mass = assembled")
    check(red["mass_rel"] < 1e-10, "%s: reduce mass check %.1e" % (study, red["mass_rel"]))
    check(red["rigid_residual"] < 1e-10,
          "%s: K_cb x rigid-body residual %.1e" % (study, red["rigid_residual"]))


def compare(st, study):
    """Rayleigh-Ritz: reduced frequencies at or above the full ones (the same
    DOFs fixed), the error falling as fixed-interface modes are added."""
    c = st["compare"]["output"]
    k = c["rigid_modes"]
    full, red = c["full_hz"][k:], c["reduced_hz"][k:]
    check(all(r >= f * (1 - 1e-9) for f, r in zip(full, red)),
          "%s: every reduced frequency >= full (%d modes)" % (study, len(full)))
    e = [s["rel_error"][k] for s in c["sweep"]]
    check(all(b <= a * (1 + 1e-9) for a, b in zip(e, e[1:])),
          "%s: first-mode error falls with modes: %s" % (study, " ".join("%.1e" % x for x in e)))
    # modes well below the truncation (the first three) match in shape
    check(min(c["mac"][k:k + 3]) > 0.999, "%s: MAC of the first 3 modes > 0.999" % study)


def modes(st, rigid, study):
    md = st["modes"]["output"]
    check(md["rigid_body_modes"] == rigid, "%s: %d rigid-body modes (got %d)"
          % (study, rigid, md["rigid_body_modes"]))
    check(md["certified"] is True, "%s: modes certified by the Sturm count" % study)
    f = md["frequencies_hz"]
    check(all(x > 1.0 for x in f[rigid:]), "%s: elastic frequencies positive" % study)
    return f


common = ["## Stages", "## Natural frequencies of the full model", "## Model", "## Mass properties", "## Reduced body", "## Timings",
          "mesh.vtu"]

# IRb6 upper arm (seed 002): shell mid-surface 95 x 135 mm, 600 mm, 5 mm
# wall, 2700 kg/m^3, four bores of radius 20 mm.
d = run("irb6-upper-arm", "--set", "h=0.06")
st = results(d)
sections(d, common)
m = st["assemble"]["output"]["mass"][0]
near(m, 2700 * 0.005 * (0.6 * 2 * (0.095 + 0.135) - 4 * math.pi * 0.02**2), 1e-4,
     "IRb6 box mass rho t A")
check(st["assemble"]["output"]["elements"] == {"S8": st["assemble"]["output"]["elements"]
                                                .get("S8", -1)}, "IRb6: only S8 shells")
body_checks(st, m, "IRb6")
check(st["reduce"]["output"]["nb"] == 12, "IRb6: 2 joint nodes x 6 DOFs at the interface")
modes(st, 6, "IRb6")
compare(st, "IRb6")

# Solid link: steel bar 300 x 40 x 20 mm with two bores of radius 10 mm.
d = run("tet10-link", "--set", "h=0.016")
st = results(d)
sections(d, common)
m = st["assemble"]["output"]["mass"][0]
near(m, 7850 * (0.3 * 0.04 * 0.02 - 2 * math.pi * 0.01**2 * 0.02), 1e-4, "link mass rho V")
check(list(st["assemble"]["output"]["elements"]) == ["C3D10"], "link: only tet10")
body_checks(st, m, "link")
# Free-free Euler-Bernoulli bar of the solid section, (4.73004^2 / 2 pi L^2)
# sqrt(E I / rho A): the bores (near the ends, where the mode moves most)
# shift it by a few per cent, shear lowers the in-plane one more (L/B = 7.5).
f = modes(st, 6, "link")
E, rho, L, B, T = 210e9, 7850.0, 0.3, 0.04, 0.02
eb = lambda I: 4.73004**2 / (2 * math.pi * L * L) * math.sqrt(E * I / (rho * B * T))
near(f[6], eb(B * T**3 / 12), 0.03, "link first bending (across T) vs Euler-Bernoulli")
near(f[7], eb(T * B**3 / 12), 0.06, "link first bending (across B) vs Euler-Bernoulli")
compare(st, "link")

# Follower plate (seed 004): steel stadium plate, 10 mm, bores and holes;
# linear quads cut the circles by chords, hence the looser tolerance.
d = run("follower-plate", "--set", "h=0.004", "--set", "rpm=5000")   # one case of the speed sweep
st = results(d)
sections(d, common)
m = st["assemble"]["output"]["mass"][0]
near(m, 7850 * 0.01 * (2 * 0.03 * 0.2 + math.pi * 0.03**2 - 2 * math.pi * 0.012**2
                       - 3 * math.pi * 0.01**2), 5e-3, "follower mass rho t A")
check(st["assemble"]["output"]["dim"] == 2, "follower: planar model")
body_checks(st, m, "follower")
check(st["reduce"]["output"]["nb"] == 6, "follower: 2 joint nodes x (UX UY RZ)")
modes(st, 3, "follower")
compare(st, "follower")

# The IRb6-like arm (seed 002) with the flexible upper-arm box: the 3D
# outputs of the study (tool deviation, joint torques, the box's gauge) reach
# the report; the joint nodes and the gauge element follow the coarse mesh.
d = run("irb6-arm", "--set", "h=0.06")
st = results(d)
sections(d, ["## At a glance", "## Time histories", "history.svg", "wrist.tool.dev",
             "shoulder.torque", "upper.g1.exx"])
ch = {c["name"]: c for c in st["simulate"]["output"]["channels"]}
check(1e-4 < ch["wrist.tool.dev"]["peak"] < 1e-2, "IRb6 arm: tool deviation peak %.3g m (0.1 .. "
      "10 mm)" % ch["wrist.tool.dev"]["peak"])
check(50 < ch["shoulder.torque"]["rms"] < 200, "IRb6 arm: shoulder torque RMS %.1f N m"
      % ch["shoulder.torque"]["rms"])
check(2e-6 < ch["upper.g1.exx"]["rms"] < 2e-5, "IRb6 arm: elbow gauge RMS strain %.3g (the "
      "element nearest the point at any mesh size; 6.0e-6 at h = 0.02, RBE3 rings)" % ch["upper.g1.exx"]["rms"])

# Ham's four-bar (seed 000), flexible coupler against a 1000x stiffer one.
d = run("ham-fourbar", "--jobs", "2")
sections(d, ["sweep over scale", "A1.angle first revolution s", "sweep_1.svg"])
E, rho, L, A = 2.1e11, 7800.0, 2.0, 1e-4
I = A * A / (4 * math.pi)
st = results(os.path.join(d, "scale=1"))
near(st["assemble"]["output"]["mass"][0], rho * A * L, 1e-12, "Ham coupler mass rho A L")
f = modes(st, 3, "Ham coupler")
near(f[3], 4.73004**2 / (2 * math.pi * L * L) * math.sqrt(E * I / (rho * A)), 1e-3,
     "Ham coupler free-free bending vs Euler-Bernoulli")


def revolution(case):
    """Time at which the crank has turned once from A1 = 1.1 rad."""
    path = os.path.join(d, case, "simulate", "history.csv")
    rows = [l.rstrip("\n").split(",") for l in open(path) if not l.startswith("#")]
    k = rows[0].index("A1.angle (rad)")
    t = [float(r[0]) for r in rows[1:]]
    a = [float(r[k]) for r in rows[1:]]
    goal = 1.1 + 2 * math.pi
    for i in range(1, len(t)):
        if a[i] >= goal:
            return t[i - 1] + (goal - a[i - 1]) / (a[i] - a[i - 1]) * (t[i] - t[i - 1])
    return math.inf


t_flex, t_stiff = revolution("scale=1"), revolution("scale=1000")
print("Ham: crank revolution %.4f s flexible, %.4f s stiff coupler" % (t_flex, t_stiff))
check(1.75 < t_stiff < 1.85, "Ham: the (nearly) rigid four-bar turns once in about 1.8 s (seed "
      "000: within its 1.85 s run)")
check(t_stiff < t_flex < 1.05 * t_stiff, "Ham: the flexible one slightly slower (seed 000)")

print("bundled: %d failed" % fails)
sys.exit(fails != 0)
