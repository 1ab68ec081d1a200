"""Reports an engineer reads at a glance (issue 16), on Ham's four-bar
(data/studies/ham-fourbar) with a compare stage (joint A fixed) added and a
unit on its sweep: every number says its unit and boundary conditions, the
crank's angle is reported by its revolution time (computed here again from
history.csv) and rate, not by a peak and RMS that grow with the run, the
reference frequency's difference has enough digits, the certification of a
dense solve is named (it printed "Sturm count (nan eigenvalues"), mode
axes have integer ticks, the sweep's plots start at 0 and f1 is plotted.

Usage: report_glance.py FLEXCMS GMSH STUDIES_DIR OUTDIR"""
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

fx, gmsh, studies, out = sys.argv[1:5]
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
fails = 0


def check(cond, what):
    global fails
    print(("ok   " if cond else "FAIL ") + what)
    fails += not cond


src = os.path.join(studies, "ham-fourbar")
for f in ("coupler.geo", "fourbar.yaml"):
    shutil.copy(os.path.join(src, f), out)
pipe = open(os.path.join(src, "pipeline.yaml")).read()
pipe = pipe.replace("  modes: 0\n", "  modes: 2\n").replace('  unit: "-"\n', '  unit: "x E"\n')
pipe = pipe.replace("simulate:\n", "compare: {fix: [A], compare: 3}\nsimulate:\n", 1)
open(os.path.join(out, "pipeline.yaml"), "w").write(pipe)
d = os.path.join(out, "run")
r = subprocess.run([fx, "run", os.path.join(out, "pipeline.yaml"), "-o", d, "--gmsh", gmsh,
                    "-q"], capture_output=True, text=True)
check(r.returncode == 0, "flexcms run exits 0 (%s)" % r.stderr.strip()[-300:])
sweep = open(os.path.join(d, "report.md")).read()
case = open(os.path.join(d, "scale=1", "report.md")).read()
every = sweep + case + open(os.path.join(d, "scale=1000", "report.md")).read()

# item 6: no NaN anywhere; the dense solve's certification is named
check(not re.search(r"\bnan\b", every, re.I), "no 'nan' in the reports")
check("Certified: complete spectrum (dense)" in case, "the dense solve's certification named")

# item 2: units, the point inertia is taken about, and an independent number
E, rho, A, L = 2.1e11, 7800.0, 1e-4, 2.0
m = rho * A * L
check("mass 1.56 kg" in case, "At a glance: mass in kg")
check("| reduced body centre of mass, m | (1, 0, 0) |" in case, "centre of mass in m, no -0")
mo = re.search(r"\| reduced body inertia Izz about the centre of mass, kg m\^2 \| ([0-9.e+-]+) \|", case)
check(mo and abs(float(mo.group(1)) - m * L * L / 12) < 1e-4 * m * L * L / 12,
      "Izz about the centre of mass = m L^2 / 12 = %.5g (%s)" % (m * L * L / 12, mo and mo.group(1)))
check("Izz about the origin, kg m^2 | 2.08 |" in case, "Izz about the origin = m L^2 / 3")
# the reference frequency: a difference of 0.003 % printed with its digits
mo = re.search(r"\| 4 \| 13\.0303 \| ([0-9.]+) \| ([+-][0-9.e+-]+) % \|", case)
check(mo is not None, "reference row with 6 digits and a difference")
if mo:
    f4 = json.load(open(os.path.join(d, "scale=1", ".run", "modes.json")))["frequencies_hz"][3]
    want = 100 * (f4 - 13.0303) / 13.0303
    got = float(mo.group(2))
    check(abs(got - want) <= 0.005 * abs(want) and abs(got) > 0,
          "difference %s %% = 100 (f - ref) / ref = %.4g %%" % (mo.group(2), want))
check("0.0 %" not in every, "no '+-0.0 %'")

# item 5: every frequency says its boundary conditions
check("**Full model**, free-free: first elastic mode" in case, "At a glance: full model free-free")
check("both interface A fixed: first elastic mode" in case, "At a glance: reduced vs full, A fixed")
check("(interface A fixed: 3 interface DOFs fixed" in case, "compare section names A fixed")
check("f1 is interface A fixed" in sweep, "sweep: f1's boundary conditions named")

# item 4: the crank: revolution time, not peak / RMS
h = list(csv.reader(l for l in open(os.path.join(d, "scale=1", "simulate", "history.csv"))
                    if not l.startswith("#")))
col = h[0].index("A1.angle (rad)")
t = [float(r[0]) for r in h[1:]]
a = [float(r[col]) for r in h[1:]]
trev = None
for i in range(1, len(t)):
    if abs(a[i] - a[0]) >= 2 * math.pi:
        f = (2 * math.pi - abs(a[i - 1] - a[0])) / (abs(a[i] - a[0]) - abs(a[i - 1] - a[0]))
        trev = t[i - 1] + f * (t[i] - t[i - 1])
        break
mo = re.search(r"first revolution takes ([0-9.]+) s", case)
check(trev is not None and mo is not None and abs(float(mo.group(1)) - trev) < 1e-3 * trev,
      "first revolution %s s, from history.csv %.5g s" % (mo and mo.group(1), trev or 0))
check(trev is not None and 1.7 < trev < 2.0, "the crank turns once in about 1.8 s (seed 000)")
check("| A1.angle | rad | turns: see below | - | - |" in case, "no peak / RMS of the angle")
check("A1.angle first revolution s" in sweep and "A1.angle RMS" not in sweep,
      "sweep: revolution time, not RMS, of the angle")

# item 1: units in the sweep table; its plots from 0; f1 plotted
check("| scale (x E) | status | DOFs | mass kg |" in sweep, "sweep header with units")
check("crank.A.x RMS m" in sweep, "channel RMS with its unit")


def yticks(svg):
    return [float(v) for v in re.findall(r'text-anchor="end">([-0-9.e+]+)<', svg)]


for f in ("sweep_f1.svg", "sweep_1.svg", "sweep_2.svg"):
    p = os.path.join(d, f)
    svg = open(p).read() if os.path.exists(p) else ""
    check(svg and 0.0 in yticks(svg), "%s: y axis from 0 (ticks %s)" % (f, yticks(svg)[:3]))
    check("scale (x E)" in svg, "%s: x label with the unit" % f)
check("![first elastic frequency against scale" in sweep, "sweep plots f1")

# item 1: a mesh-convergence sweep has its plot: Ham's coupler free-free in
# n = 1, 2, 4 planar beams (consistent mass: Rayleigh-Ritz upper bounds
# falling to the Euler-Bernoulli 13.0303 Hz), plotted from 0 with the unit
ms = os.path.join(out, "mesh")
os.makedirs(ms)
geo = open(os.path.join(src, "coupler.geo")).read()
check("Transfinite Curve{1} = 11;" in geo, "coupler.geo: 10 elements by Transfinite")
open(os.path.join(ms, "coupler.geo"), "w").write(
    geo.replace("Transfinite Curve{1} = 11;", "DefineConstant[ n = 10 ];\nTransfinite Curve{1} = n + 1;"))
open(os.path.join(ms, "pipeline.yaml"), "w").write("""title: "free-free rod: mesh convergence"
parameters: {n: 10}
model:
  geometry: coupler.geo
  gmsh_dim: 1
  set: {n: "${n}"}
  dim: 2
  sections: ["COUPLER:beam:E=2.1e11,nu=0.3,rho=7800,A=1e-4,Iy=7.958e-10,Iz=7.958e-10,J=1.5916e-9"]
assemble: {}
modes: {count: 6}
sweep: {parameter: n, unit: elements, values: [1, 2, 4]}
""")
r = subprocess.run([fx, "run", os.path.join(ms, "pipeline.yaml"), "-o", os.path.join(ms, "run"),
                    "--gmsh", gmsh, "-q"], capture_output=True, text=True)
check(r.returncode == 0, "mesh sweep: flexcms run exits 0 (%s)" % r.stderr.strip()[-300:])
msw = open(os.path.join(ms, "run", "report.md")).read()
check("| n (elements) | status | DOFs |" in msw, "mesh sweep: the parameter's unit in the table")
f1 = [float(v) for v in re.findall(r"\| ok \| [0-9]+ \| [^|]+ \| ([0-9.]+) \|", msw)]
check(len(f1) == 3 and f1[0] > f1[1] > f1[2] > 13.0303 and f1[2] < 1.002 * 13.0303,
      "mesh sweep: f1 %s Hz falls to Euler-Bernoulli 13.0303 Hz from above" % f1)
check("![first elastic frequency against n" in msw, "mesh sweep: f1 plotted")
p = os.path.join(ms, "run", "sweep_f1.svg")
svg = open(p).read() if os.path.exists(p) else ""
check(svg and 0.0 in yticks(svg) and "n (elements)" in svg,
      "mesh sweep: sweep_f1.svg from 0 (ticks %s), x label with the unit" % yticks(svg)[:3])
# every bundled sweep over numbers names its parameter's unit (a sweep
# over names, such as kr5-flexible's links, has none)
for root, _, files in os.walk(studies):
    for f in files:
        if f.endswith(".yaml"):
            y = open(os.path.join(root, f)).read()
            vals = re.search(r"^sweep:(?:\n  .*)*?\n  values: *\[([^\]]*)\]", y, re.M)
            named = vals and not all(re.fullmatch(r"[-+0-9.eE]+", v.strip())
                                     for v in vals.group(1).split(",") if v.strip())
            if re.search(r"^sweep:", y, re.M) and not named:
                check(re.search(r"^sweep:.*(\n  .*)*\n  unit:", y, re.M) is not None,
                      "%s/%s: the sweep has a unit" % (os.path.basename(root), f))

# item 6: mode-number axes: integer ticks only
for f in ("modes.svg", "frequencies.svg"):
    svg = open(os.path.join(d, "scale=1", f)).read()
    xt = re.findall(r'text-anchor="middle">([-0-9.e+]+)</text>', svg)
    check(xt and all(float(v) == int(float(v)) for v in xt), "%s: integer mode ticks %s" % (f, xt))
# item 7: pictures of the mode shapes.  Ham's free-free coupler, first
# bending mode (mode 4): the drawn deflection changes sign twice, at
# 0.2242 L and 0.7758 L (Euler-Bernoulli free-free beam, beta L = 4.73004).
def paths(svg):
    out = []
    for d_ in re.findall(r'<path fill="none" stroke="[^"]*" stroke-width="[^"]*" d="([^"]*)"', svg):
        out.append([float(v) for v in re.findall(r"[-0-9.]+", d_)])
    return out


p4 = os.path.join(d, "scale=1", "mode_4.svg")
svg = open(p4).read() if os.path.exists(p4) else ""
check("![mode 4](mode_4.svg)" in case, "the case report shows mode 4's picture")
pp = paths(svg)
check(len(pp) == 2 and len(pp[0]) == len(pp[1]) == 40, "undeformed and deformed mesh, 10 edges each")
if len(pp) == 2 and len(pp[0]) == len(pp[1]):
    und, dfm = pp
    node = {}
    for i in range(0, len(und), 2):
        node[und[i]] = dfm[i + 1] - und[i + 1]       # screen x -> transverse offset
    xs = sorted(node)
    zero = []
    for a, b in zip(xs, xs[1:]):
        if node[a] * node[b] < 0:
            zero.append(a + (b - a) * node[a] / (node[a] - node[b]))
    rel = [(z - xs[0]) / (xs[-1] - xs[0]) for z in zero]
    check(len(rel) == 2 and abs(rel[0] - 0.2242) < 0.01 and abs(rel[1] - 0.7758) < 0.01,
          "mode 4 nodal points at %s L (0.2242, 0.7758)" % ["%.4f" % v for v in rel])

# a solid: a 2 x 2 x 2 block of hex8, free-free: the picture draws the outer
# faces' edges, 54 less the 6 inside the block
blk = os.path.join(out, "block")
os.makedirs(blk)
with open(os.path.join(blk, "block.inp"), "w") as f:
    f.write("*NODE\n")
    nid = lambda i, j, k: 1 + i + 3 * j + 9 * k
    for k in range(3):
        for j in range(3):
            for i in range(3):
                f.write("%d, %g, %g, %g\n" % (nid(i, j, k), 0.05 * i, 0.02 * j, 0.01 * k))
    f.write("*ELEMENT, TYPE=C3D8, ELSET=BLOCK\n")
    e = 1
    for k in range(2):
        for j in range(2):
            for i in range(2):
                c = [nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j + 1, k), nid(i, j + 1, k)]
                c += [n + 9 for n in c]
                f.write("%d, %s\n" % (e, ", ".join(map(str, c))))
                e += 1
    f.write("*MATERIAL, NAME=STEEL\n*ELASTIC\n2.1e11, 0.3\n*DENSITY\n7850\n"
            "*SOLID SECTION, ELSET=BLOCK, MATERIAL=STEEL\n")
with open(os.path.join(blk, "pipeline.yaml"), "w") as f:
    f.write('title: "block <b>&"\nmodel: {mesh: block.inp}\nassemble: {}\nmodes: {count: 9}\n')
r = subprocess.run([fx, "run", os.path.join(blk, "pipeline.yaml"), "-o", os.path.join(blk, "run"),
                    "-q"], capture_output=True, text=True)
check(r.returncode == 0, "block: flexcms run exits 0 (%s)" % r.stderr.strip()[-300:])
p7 = os.path.join(blk, "run", "mode_7.svg")
svg = open(p7).read() if os.path.exists(p7) else ""
pp = paths(svg)
check(len(pp) == 2 and len(pp[0]) == 4 * 48, "block: 48 outer edges drawn (%d)"
      % (len(pp[0]) // 4 if pp else 0))
check(len(pp) == 2 and pp[0] != pp[1], "block: the mode shape moves the mesh")
check("<b>" not in open(os.path.join(blk, "run", "report.html")).read(), "block: title escaped")
print("report_glance: %d failed" % fails)
sys.exit(1 if fails else 0)
