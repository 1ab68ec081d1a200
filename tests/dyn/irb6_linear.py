"""The IRb6-like arm (seed 002): natural frequencies of the assembled
two-link arm in a pose, linearised by `flexcms linearize`, against a full FE
model of the same assembly solved by `flexcms modes`.

Both links are thin-walled aluminium boxes of 8-node shells
(tests/dyn/arm_box.geo, 5 mm wall): the lower arm 0.55 m long with joints
0.45 m apart (seed 002's DH a2), 140 x 160 mm; the upper arm seed 002's
box, 0.6 m, 95 x 135 mm mid-surface, joints 0.5 m apart.  Each is reduced
by `flexcms reduce` with its two bearing rings tied by RBE2 to joint
centre nodes (Craig-Bampton, 20 fixed-interface modes).  The arm stands in
a vertical plane, the lower arm raised 1.0 rad and the upper arm at -0.3
rad (elbow -1.3 rad), joint axes along z; the shoulder is fixed to the
ground.  The full model puts both meshes, posed, in one deck, with the
rings tied to joint centre nodes the same way (*RIGID BODY; the upper arm's
free wrist ring too, since its reduced body has it as an interface):

- elbow locked: both elbow rings on one centre node (the two centre nodes
  tied rigidly); the study has a fixed elbow joint;
- elbow with a joint stiffness k about its axis: the two centre nodes
  joined by SPRING2 elements (k on RZ, a penalty 1e12 on the other five
  components); the study has a revolute elbow with a flexible-joint
  driver (motor locked, spring k in series).

No gravity in either (the FE model has no preload); the study with gravity
is linearised too and its shift reported.

Usage: irb6_linear.py FLEXCMS GMSH GEO OUTDIR [NMODES]"""
import json
import math
import os
import subprocess
import sys
import time

fx, gmsh, geo, out = [os.path.abspath(p) if os.path.exists(p) else p for p in sys.argv[1:4]] + [os.path.abspath(sys.argv[4])]
os.makedirs(out, exist_ok=True)
SECTION = "ARM:shell:E=70e9,nu=0.33,rho=2700,t=0.005"
NMODES = int(sys.argv[5]) if len(sys.argv) > 5 else 20
H = 0.04                      # mesh size (m)
TH1, TH2 = 1.0, -0.3          # lower and upper arm rotations about z (rad)
K_ELBOW = 2.7e3               # N m / rad: about 14 Hz with the upper arm (seed 002, 6.3)
PENALTY = 1e12
LINKS = {"lower": {"L": 0.55, "W": 0.14, "H": 0.16},
         "upper": {"L": 0.6, "W": 0.095, "H": 0.135}}
env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
fails = checks = 0


def run(*args, cwd=out):
    r = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("FAIL: %s: exit %d\n%s" % (" ".join(args), r.returncode, r.stderr))
    return r.stdout


def check(cond, what):
    global fails, checks
    checks += 1
    if not cond:
        print("FAIL:", what)
        fails += 1


def read_msh22(path):
    """Nodes {id: xyz}, 8-node quads [ids], ring node sets {name: set}."""
    lines = open(path).read().split("\n")
    names, nodes, quads, rings = {}, {}, [], {}
    i = 0
    while i < len(lines):
        s = lines[i].strip()
        if s == "$PhysicalNames":
            for k in range(int(lines[i + 1])):
                dim, tag, name = lines[i + 2 + k].split(None, 2)
                names[int(tag)] = name.strip('"')
        elif s == "$Nodes":
            n = int(lines[i + 1])
            for k in range(n):
                f = lines[i + 2 + k].split()
                nodes[int(f[0])] = [float(v) for v in f[1:4]]
        elif s == "$Elements":
            n = int(lines[i + 1])
            for k in range(n):
                f = [int(v) for v in lines[i + 2 + k].split()]
                typ, ntag = f[1], f[2]
                phys = names.get(f[3], "")
                conn = f[3 + ntag:]
                if typ == 16:
                    # orient every shell's normal outwards (away from the box
                    # axis, the x axis): gmsh's fragments do not agree, and
                    # CalculiX averages nodal normals
                    x = [nodes[v] for v in conn[:4]]
                    a = [x[1][k] - x[0][k] for k in range(3)]
                    b = [x[3][k] - x[0][k] for k in range(3)]
                    nrm = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                           a[0] * b[1] - a[1] * b[0]]
                    cy = sum(v[1] for v in x) / 4
                    cz = sum(v[2] for v in x) / 4
                    if nrm[1] * cy + nrm[2] * cz < 0:
                        conn = [conn[0], conn[3], conn[2], conn[1],
                                conn[7], conn[6], conn[5], conn[4]]
                    quads.append(conn)
                elif typ == 8:
                    rings.setdefault(phys, set()).update(conn)
        i += 1
    return nodes, quads, rings


def rz(th, x):
    c, s = math.cos(th), math.sin(th)
    return [c * x[0] - s * x[1], s * x[0] + c * x[1], x[2]]


def idlines(ids, per=12):
    ids = sorted(ids)
    return "\n".join(", ".join(str(v) for v in ids[k:k + per]) for k in range(0, len(ids), per))


t0 = time.time()
link = {}
for name, p in LINKS.items():
    msh = name + ".msh"
    run(gmsh, "-2", geo, "-setnumber", "L", str(p["L"]), "-setnumber", "W", str(p["W"]),
        "-setnumber", "H", str(p["H"]), "-setnumber", "h", str(H), "-format", "msh22", "-o", msh)
    run(fx, "reduce", "-q", "--dim", "3", msh, "--section", SECTION, "--joint", "A=RING_A:rbe2",
        "--joint", "B=RING_B:rbe2", "-i", "A,B", "-n", str(NMODES), "-o", name + ".h5")
    info = json.loads(run(fx, "info", "--json", name + ".h5"))
    nodes, quads, rings = read_msh22(os.path.join(out, msh))
    link[name] = {"nodes": nodes, "quads": quads, "rings": rings, "info": info,
                  "A": info["interface"][0], "B": info["interface"][1]}
    check(abs(info["interface"][1]["xyz"][0] - info["interface"][0]["xyz"][0]
              - (p["L"] - 0.1)) < 1e-9, name + " joint distance")
t_reduce = time.time() - t0

# poses: lower arm about its joint A at the origin, upper arm's A at lower's B
lo, up = link["lower"], link["upper"]
cA, cB, uA = lo["A"]["xyz"], lo["B"]["xyz"], up["A"]["xyz"]
R1 = [-v for v in rz(TH1, cA)]
elbow = rz(TH1, [cB[k] - cA[k] for k in range(3)])
ru = rz(TH2, uA)
R2 = [elbow[k] - ru[k] for k in range(3)]
OFF = 100000                  # upper arm node and element ids


def posed(name, x):
    th, R = (TH1, R1) if name == "lower" else (TH2, R2)
    y = rz(th, x)
    return [R[k] + y[k] for k in range(3)]


def deck(path, spring):
    with open(os.path.join(out, path), "w") as f:
        f.write("*HEADING\nIRb6-like arm, two shell links, elbow %s\n"
                % ("spring %g N m/rad" % K_ELBOW if spring else "locked"))
        f.write("*NODE\n")
        for name, off in (("lower", 0), ("upper", OFF)):
            for i, x in sorted(link[name]["nodes"].items()):
                y = posed(name, x)
                f.write("%d, %.12g, %.12g, %.12g\n" % (i + off, y[0], y[1], y[2]))
        f.write("900001, 0, 0, 0\n")
        f.write("900002, %.12g, %.12g, %.12g\n" % tuple(elbow))
        f.write("900004, %.12g, %.12g, %.12g\n" % tuple(posed("upper", up["B"]["xyz"])))
        if spring:
            f.write("900003, %.12g, %.12g, %.12g\n" % tuple(elbow))
        for name, off in (("lower", 0), ("upper", OFF)):
            f.write("*ELEMENT, TYPE=S8, ELSET=%s\n" % name.upper())
            for k, q in enumerate(link[name]["quads"]):
                f.write("%d, %s\n" % (off + k + 1, ", ".join(str(v + off) for v in q)))
        f.write("*NSET, NSET=L_RA\n%s\n" % idlines(lo["rings"]["RING_A"]))
        f.write("*NSET, NSET=L_RB\n%s\n" % idlines(lo["rings"]["RING_B"]))
        f.write("*NSET, NSET=U_RA\n%s\n" % idlines(v + OFF for v in up["rings"]["RING_A"]))
        f.write("*NSET, NSET=U_RB\n%s\n" % idlines(v + OFF for v in up["rings"]["RING_B"]))
        f.write("*MATERIAL, NAME=AL\n*ELASTIC\n70e9, 0.33\n*DENSITY\n2700\n")
        for s in ("LOWER", "UPPER"):
            f.write("*SHELL SECTION, ELSET=%s, MATERIAL=AL\n0.005\n" % s)
        f.write("*RIGID BODY, NSET=L_RA, REF NODE=900001\n")
        # the wrist bore: free, but its ring rigid as in the reduced body
        f.write("*RIGID BODY, NSET=U_RB, REF NODE=900004\n")
        if spring:
            f.write("*RIGID BODY, NSET=L_RB, REF NODE=900002\n")
            f.write("*RIGID BODY, NSET=U_RA, REF NODE=900003\n")
            for c in range(1, 7):
                f.write("*ELEMENT, TYPE=SPRING2, ELSET=SP%d\n%d, 900002, 900003\n"
                        % (c, 990000 + c))
                f.write("*SPRING, ELSET=SP%d\n%d, %d\n%.17g\n"
                        % (c, c, c, K_ELBOW if c == 6 else PENALTY))
        else:
            f.write("*NSET, NSET=ELBOW\nL_RB, U_RA\n")
            f.write("*RIGID BODY, NSET=ELBOW, REF NODE=900002\n")
        f.write("*BOUNDARY\n900001, 1, 6\n")
        f.write("*STEP\n*FREQUENCY\n10\n*END STEP\n")


def study(path, spring, gravity):
    q = lambda th: "[%.17g, 0, 0, %.17g]" % (math.cos(th / 2), math.sin(th / 2))
    v = lambda x: "[%.17g, %.17g, %.17g]" % tuple(x)
    s = ["title: \"IRb6-like arm: shell lower and upper arms, elbow %s\"" %
         ("spring" if spring else "locked"), "dim: 3",
         "ground:", "  points: {O: [0, 0, 0]}", "bodies:"]
    for name, th, R in (("lower", TH1, R1), ("upper", TH2, R2)):
        a, b = link[name]["A"]["node"], link[name]["B"]["node"]
        s += ["  - {name: %s, type: flexible, file: %s.h5, reference: clamped, nodes: [%d],"
              % (name, name, a),
              "     position: %s, quat: %s, points: {A: %d, B: %d}}" % (v(R), q(th), a, b)]
    s += ["joints:", "  - {name: shoulder, type: fixed, points: [ground.O, lower.A]}"]
    if spring:
        s += ["  - {name: elbow, type: revolute, axis: [0, 0, 1], points: [lower.B, upper.A]}",
              "drivers:",
              "  - {joint: elbow, motion: \"0\", stiffness: %.17g, damping: 0}" % K_ELBOW]
    else:
        s += ["  - {name: elbow, type: fixed, points: [lower.B, upper.A]}"]
    if gravity:
        s += ["gravity: [0, -9.81, 0]"]
    s += ["analysis: {type: transient, t_end: 0.01, step: 1.0e-3}"]
    open(os.path.join(out, path), "w").write("\n".join(s) + "\n")


NCMP = 6
results = {}
for spring in (0, 1):
    tag = "spring" if spring else "locked"
    deck("arm_%s.inp" % tag, spring)
    study("arm_%s.yaml" % tag, spring, 0)
    study("arm_%s_g.yaml" % tag, spring, 1)
    t1 = time.time()
    lin = json.loads(run(fx, "linearize", "-q", "--json", "arm_%s.yaml" % tag))
    t_lin = time.time() - t1
    lin_g = json.loads(run(fx, "linearize", "-q", "--json", "--equilibrium",
                           "arm_%s_g.yaml" % tag))
    t1 = time.time()
    fe = json.loads(run(fx, "modes", "-q", "--json", "-n", "10", "arm_%s.inp" % tag))
    t_fe = time.time() - t1
    ffe = fe["frequencies_hz"]
    fl, fg = lin["frequencies_hz"], lin_g["frequencies_hz"]
    dev = [fl[k] / ffe[k] - 1 for k in range(NCMP)]
    grav = [fg[k] / fl[k] - 1 for k in range(NCMP)]
    results[tag] = (fl, ffe, dev, grav)
    print("elbow %s: %d DOFs linearised (%.2f s) vs full FE %d equations (%.2f s)"
          % (tag, lin["dofs"], t_lin, fe["dofs"], t_fe))
    for k in range(NCMP):
        print("  mode %d: linearised %9.3f Hz, full FE %9.3f Hz, deviation %+.2e; "
              "with gravity (equilibrium) %+.1e" % (k + 1, fl[k], ffe[k], dev[k], grav[k]))
    for k in range(NCMP):
        # Craig-Bampton with 20 modes per link: from above (Ritz), within 0.3 %
        check(-1e-6 < dev[k] < 3e-3, "%s mode %d: deviation %.3g" % (tag, k + 1, dev[k]))
        check(abs(grav[k]) < 1e-3, "%s mode %d: gravity shift %.3g" % (tag, k + 1, grav[k]))
    if spring:
        check(10 < fl[0] < 20, "the elbow spring mode near 14 Hz: %.3g" % fl[0])
print("reduction of both links %.1f s; total %.1f s" % (t_reduce, time.time() - t0))
print("%d passed, %d failed" % (checks - fails, fails))
sys.exit(1 if fails else 0)
