"""The bundled study geometries mesh with gmsh into what their studies need,
with the size the drawings give (hand formulas below, independent of gmsh
and flexcms): element types, physical groups (the bearing rings), and the
area or volume of the mesh against the geometry's.

Usage: mesh_check.py GMSH STUDIES_DIR OUTDIR"""
import json
import math
import os
import subprocess
import sys

gmsh, studies, out = sys.argv[1:4]
os.makedirs(out, exist_ok=True)
here = os.path.dirname(os.path.abspath(__file__))
fails = 0


def check(cond, what):
    global fails
    if not cond:
        print("FAIL:", what)
        fails += 1


def mesh(geo, dim, h, name):
    path = os.path.join(out, name + ".msh")
    subprocess.run([gmsh, "-%d" % dim, "-setnumber", "h", str(h), "-format", "msh41",
                    os.path.join(studies, geo), "-o", path],
                   check=True, stdout=subprocess.DEVNULL)
    r = subprocess.run(["/usr/bin/python3", os.path.join(here, "mesh_measure.py"), path],
                       check=True, capture_output=True, text=True)
    return json.loads(r.stdout)


def near(got, want, rtol, what):
    err = abs(got - want) / abs(want)
    print("%-34s %.9g  want %.9g  rel %.2e (tol %.0e)" % (what, got, want, err, rtol))
    check(err <= rtol, what)
    return err


# IRb6 upper arm (seed 002, 6.1): mid-surface 95 x 135 mm, 600 mm long, four
# bores of radius 20 mm.  Quadratic edges put mid-side nodes on the circles,
# so only the curvature error of a parabola remains (< 1e-4 at these sizes).
L, W, H, R = 0.6, 0.095, 0.135, 0.02
arm_area = L * 2 * (W + H) - 4 * math.pi * R**2
for h in (0.04, 0.02):
    m = mesh("irb6-upper-arm/arm.geo", 2, h, "arm_%g" % h)
    check(set(m["cells"]) <= {"quad8", "line3"}, "arm h=%g: only 8-node quads (got %s)"
          % (h, m["cells"]))
    print("arm h=%g: %d elements, %d nodes" % (h, m["cells"].get("quad8", 0), m["nodes"]))
    near(m["area"], arm_area, 1e-4, "arm h=%g mid-surface area" % h)
    # both side walls' bore edges in each ring: 2 circles of line3 elements
    for g in ("RING_A", "RING_B"):
        check(m["group_nodes"].get(g, 0) >= 16, "arm %s has nodes" % g)
print("arm mass: %.4f kg (rho t area; the seed's 0.6 m * 2.3e-3 m^2 * 2700 = %.4f kg "
      "without the bores)" % (2700 * 0.005 * arm_area, 0.6 * 2.3e-3 * 2700))

# Follower plate (seed 004): a stadium with two bores and three holes.
# Linear quads cut the circles by chords: the area error is O(h^2).
L, R, RB, RH = 0.2, 0.03, 0.012, 0.01
plate_area = 2 * R * L + math.pi * R**2 - 2 * math.pi * RB**2 - 3 * math.pi * RH**2
errs = []
for h in (0.008, 0.004):
    m = mesh("follower-plate/follower.geo", 2, h, "follower_%g" % h)
    check(set(m["cells"]) <= {"quad", "line"}, "follower h=%g: only 4-node quads (got %s)"
          % (h, m["cells"]))
    errs.append(near(m["area"], plate_area, 1e-2, "follower h=%g area" % h))
    for g in ("BORE_A", "BORE_B"):
        check(m["group_nodes"].get(g, 0) >= 8, "follower %s has nodes" % g)
check(errs[1] < 0.4 * errs[0], "follower area converges like h^2 (%.2e -> %.2e)" % tuple(errs))

# Solid link: a bar with two bores, tet10.
L, B, T, RB = 0.3, 0.04, 0.02, 0.01
link_vol = L * B * T - 2 * math.pi * RB**2 * T
m = mesh("tet10-link/link.geo", 3, 0.01, "link")
check("tetra10" in m["cells"] and set(m["cells"]) <= {"tetra10", "triangle6"},
      "link: tet10 (got %s)" % m["cells"])
near(m["volume"], link_vol, 1e-4, "link volume")
check(m["min_jacobian"] > 0, "link: no tangled tet10 (min det J %g)" % m["min_jacobian"])
for g in ("BORE_A", "BORE_B"):
    check(m["group_nodes"].get(g, 0) >= 20, "link %s has nodes" % g)

print("mesh_check: %d failed" % fails)
sys.exit(fails != 0)
