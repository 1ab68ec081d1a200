"""The reduced-body file read by h5py (Debian's python3-h5py).

body_dump writes a body and the values the C side holds; this script reads
the file with h5py, checks the documented shapes (docs/body-file.md), that
the values are those of the C side, and re-checks two properties
independently in NumPy: K_cb times the interface rigid-body vectors is ~0,
and the rigid-body mass of M_cb is rho A L.  Usage: h5_body.py BODY_DUMP WORKDIR
"""
import os
import subprocess
import sys

import h5py
import numpy as np

dump, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
body, values = os.path.join(work, "beam.h5"), os.path.join(work, "beam.txt")
subprocess.run([dump, body, values], check=True)
c = {}
for line in open(values):
    name, k, v = line.split()
    c.setdefault(name, {})[int(k)] = float(v)
fails = 0


def expect(cond, what):
    global fails
    if not cond:
        print("FAIL:", what)
        fails += 1


n, nb, nrec = int(c["n"][0]), int(c["nb"][0]), int(c["nrec"][0])
with h5py.File(body, "r") as f:
    expect(f.attrs["format"] == b"flexcms reduced body" or
           f.attrs["format"] == "flexcms reduced body", "format attribute")
    expect(int(f.attrs["format_version"]) == 3, "format_version")
    expect(int(f.attrs["n"]) == n and int(f.attrs["nb"]) == nb, "sizes")
    shapes = {"K": (n, n), "M": (n, n), "interface/dof_node": (nb,),
              "interface/dof_comp": (nb,), "interface/node": (2,),
              "interface/xyz": (2, 3), "modes/freq_hz": (0,), "inertia/mass": (),
              "inertia/first_moment": (3,), "inertia/J": (3, 3), "inertia/Ct": (3, n),
              "inertia/Cr": (3, n), "inertia/S": (3, 3, n, n), "inertia/sx": (3, 3, n),
              "checks/rigid_residual": (), "recovery/T": (nrec, n),
              "recovery/node": (nrec,), "recovery/comp": (nrec,)}
    for name, shape in shapes.items():
        expect(name in f and f[name].shape == shape,
               f"{name}: shape {f[name].shape if name in f else None}, want {shape}")
    K, M = f["K"][()], f["M"][()]
    # The C side is column-major: entry k is (k % n, k // n).
    for k, v in c["K"].items():
        expect(K[k % n, k // n] == v, f"K entry {k}")
    for k, v in c["M"].items():
        expect(M[k % n, k // n] == v, f"M entry {k}")
    Ct = f["inertia/Ct"][()]
    for k, v in c["Ct"].items():
        expect(Ct[k % 3, k // 3] == v, f"Ct entry {k}")
    T = f["recovery/T"][()]
    for k, v in c["Trec"].items():
        expect(T[k % nrec, k // nrec] == v, f"recovery/T entry {k}")
    expect(list(f["recovery/node"][()]) == [4, 4, 4], "recovery nodes")
    expect(float(f["inertia/mass"][()]) == c["mass"][0], "mass")
    comp = f["interface/dof_comp"][()]
    expect([int(x) for x in comp] == [int(c["bcomp"][k]) for k in range(nb)], "dof_comp")
    xyz = f["interface/xyz"][()]
    node = list(f["interface/node"][()])
    dnode = f["interface/dof_node"][()]
    # Planar rigid fields on the interface: t_x, t_y and r_z = (-y, x, 1).
    R = np.zeros((nb, 3))
    for k in range(nb):
        x = xyz[node.index(dnode[k])]
        R[k] = {1: (1, 0, -x[1]), 2: (0, 1, x[0]), 6: (0, 0, 1)}[int(comp[k])]
    Kbb = K[:nb, :nb]
    res = np.linalg.norm(Kbb @ R) / (np.linalg.norm(Kbb) * np.linalg.norm(R))
    expect(res < 1e-10, f"K_cb R_b residual {res:.3g}")
    m = R[:, 0] @ M[:nb, :nb] @ R[:, 0]
    expect(abs(m - c["rho_A_L"][0]) <= 1e-12 * m, f"rigid mass {m!r} vs rho A L")
    expect(np.allclose(K, K.T, rtol=0, atol=1e-12 * abs(K).max()), "K symmetric")
print(f"h5_body: {fails} failed")
sys.exit(1 if fails else 0)
