"""flexcms assemble against independent readers and an independent model.

K and M exported by `flexcms assemble --mtx` are read with scipy.io.mmread
and compared with a direct-stiffness assembly of the same planar truss
written here in numpy (EA/L axial bars; consistent mass rho A L / 6 [2 1; 1 2]
in both directions).  The VTU files are read with meshio: point coordinates
must equal the deck's, point data the fields written, cells the deck's
connectivity.  Usage: assemble_check.py FLEXCMS VTU_FIELD DATA_DIR OUT_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import scipy.io
import meshio

flexcms, vtu_field, data, out = sys.argv[1:5]
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
fails = 0


def check(cond, what):
    global fails
    if not cond:
        print("FAIL:", what)
        fails += 1


def parse_deck(path):
    """Nodes, elements, section areas and boundaries of the small deck."""
    nodes, elems, area, fixed = {}, {}, {}, []
    kw, elset = None, None
    for line in open(path):
        line = line.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            parts = [p.strip().upper() for p in line[1:].split(",")]
            kw = parts[0]
            params = dict(p.split("=") for p in parts[1:] if "=" in p)
            elset = params.get("ELSET")
            continue
        f = [v.strip() for v in line.split(",")]
        if kw == "NODE":
            nodes[int(f[0])] = [float(v) for v in f[1:]] + [0.0] * (4 - len(f))
        elif kw == "ELEMENT":
            elems[int(f[0])] = ([int(v) for v in f[1:]], elset)
        elif kw == "SOLID SECTION":
            area[elset] = float(f[0])
        elif kw == "BOUNDARY":
            a = int(f[1]); b = int(f[2]) if len(f) > 2 else a
            fixed += [(int(f[0]), c) for c in range(a, b + 1)]
    return nodes, elems, area, fixed


deck = os.path.join(data, "truss2d.inp")
nodes, elems, area, fixed = parse_deck(deck)
E, rho = 2.1e11, 7850.0
mtx, vtu = os.path.join(out, "mtx"), os.path.join(out, "truss.vtu")
r = subprocess.run([flexcms, "assemble", "--json", "--mtx", mtx, "--vtu", vtu, deck],
                   capture_output=True, text=True)
check(r.returncode == 0, "flexcms assemble exit %d: %s" % (r.returncode, r.stderr))
summary = json.loads(r.stdout)

# Reference model in all DOFs, then the free ones by the exported DOF map.
ids = sorted(nodes)
col = {(n, c): 2 * i + c - 1 for i, n in enumerate(ids) for c in (1, 2)}
Kf = np.zeros((2 * len(ids), 2 * len(ids)))
Mf = np.zeros_like(Kf)
total = 0.0
for e, (conn, es) in elems.items():
    x1, x2 = np.array(nodes[conn[0]][:2]), np.array(nodes[conn[1]][:2])
    L = np.linalg.norm(x2 - x1)
    d = (x2 - x1) / L
    A = area[es]
    total += rho * A * L
    k = E * A / L * np.outer(d, d)
    dofs = [col[(conn[0], 1)], col[(conn[0], 2)], col[(conn[1], 1)], col[(conn[1], 2)]]
    ke = np.block([[k, -k], [-k, k]])
    me = rho * A * L / 6 * np.kron(np.array([[2.0, 1.0], [1.0, 2.0]]), np.eye(2))
    Kf[np.ix_(dofs, dofs)] += ke
    Mf[np.ix_(dofs, dofs)] += me

dofmap = [tuple(int(v) for v in l.split()) for l in open(os.path.join(mtx, "dofs.txt"))
          if l.strip() and not l.startswith("#")]
free = [(n, c) for n in ids for c in (1, 2) if (n, c) not in fixed]
check(sorted(dofmap) == sorted(free), "DOF map %s != free DOFs %s" % (dofmap, free))
sel = [col[d] for d in dofmap]
K = scipy.io.mmread(os.path.join(mtx, "K.mtx")).toarray()
M = scipy.io.mmread(os.path.join(mtx, "M.mtx")).toarray()
Kref, Mref = Kf[np.ix_(sel, sel)], Mf[np.ix_(sel, sel)]
ek = np.abs(K - Kref).max() / np.abs(Kref).max()
em = np.abs(M - Mref).max() / np.abs(Mref).max()
print("K rel. error %.2e, M rel. error %.2e (%d DOFs)" % (ek, em, len(sel)))
check(K.shape == (len(free), len(free)), "K shape %s" % (K.shape,))
check(ek < 1e-13 and em < 1e-13, "K/M differ from the reference")
check(summary["dofs"] == len(free), "json dofs")
check(summary["elements"] == {"T3D2": 7} or sum(summary["elements"].values()) == 7,
      "json elements %s" % summary["elements"])
check(abs(summary["mass"][0] - total) < 1e-12 * total and
      abs(summary["mass"][1] - total) < 1e-12 * total,
      "json mass %s, want %.17g" % (summary["mass"], total))

# The mesh read back by meshio.
g = meshio.read(vtu)
nid = g.point_data["node_id"]
check(len(g.points) == len(nodes), "vtu points")
for i, n in enumerate(nid):
    check(list(g.points[i]) == nodes[int(n)][:3], "vtu point of node %d" % n)
lines = g.cells_dict["line"]
eid = g.cell_data_dict["element_id"]["line"]
for k, e in enumerate(eid):
    check([int(nid[j]) for j in lines[k]] == elems[int(e)][0], "vtu cell %d" % e)

# The same mesh written with raw binary arrays reads back identically.
vtub = os.path.join(out, "truss_bin.vtu")
r = subprocess.run([flexcms, "assemble", "--vtu", vtub, "--vtu-binary", deck],
                   capture_output=True, text=True)
check(r.returncode == 0, "assemble --vtu-binary: %s" % r.stderr)
b = meshio.read(vtub)
check(np.array_equal(b.points, g.points) and np.array_equal(b.cells_dict["line"], lines)
      and np.array_equal(b.point_data["node_id"], nid)
      and np.array_equal(b.cell_data_dict["element_id"]["line"], eid),
      "binary VTU reads back as the ASCII one")
check(b'format="appended"' in open(vtub, "rb").read(), "binary VTU is appended raw data")

# Point data, and a .pvd series, with a 20-node brick mesh (VTK order);
# the second file of the series is binary.
r = subprocess.run([vtu_field, os.path.join(data, "mixed3d.inp"), out],
                   capture_output=True, text=True)
check(r.returncode == 0, "vtu_field: %s" % r.stderr)
root = ET.parse(os.path.join(out, "series.pvd")).getroot()
sets = root.find("Collection").findall("DataSet")
check([float(d.get("timestep")) for d in sets] == [0.0, 0.125], "pvd times")
for s, d in enumerate(sets):
    g = meshio.read(os.path.join(out, d.get("file")))
    x = g.points
    want = np.column_stack([x[:, 0] + 2 * x[:, 1] + s, x[:, 0] * x[:, 1] - x[:, 2],
                            0.1 * g.point_data["node_id"]])
    check(np.array_equal(g.point_data["displacement"], want), "vector field step %d" % s)
    check(np.array_equal(g.point_data["scalar <&>"].ravel(), x[:, 0] ** 2 - 0.5 * s),
          "scalar field step %d" % s)
    hexa = g.cells_dict.get("hexahedron20")
    check(hexa is not None and list(g.point_data["node_id"][hexa[0]]) == list(range(1, 21)),
          "hex20 connectivity in flexcms (= VTK) order")
print("assemble_check: %d failed" % fails)
sys.exit(1 if fails else 0)
