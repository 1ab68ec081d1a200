"""Writes a link deck for the reduction benchmark: a plate strip L x W
(shell S4, thickness t) or a bar L x W x H (solid C3D8), steel, with its two
end edges (faces) tied by *RIGID BODY to joint nodes JA and JB at their
centres: two 6-DOF joint interfaces.  Usage:
  reduce_gen.py S4|C3D8 NX NY [NZ] OUT.inp
"""
import sys

kind, nx, ny = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
nz = int(sys.argv[4]) if kind == "C3D8" else 0
out = sys.argv[-1]
L, W, H, t = 1.0, 0.1, 0.02, 0.005
with open(out, "w") as f:
    f.write(f"** flexcms bench: {kind} link {nx} x {ny} x {nz}\n*NODE\n")
    nk = nz + 1 if kind == "C3D8" else 1

    def nid(i, j, k=0):
        return 1 + i + (nx + 1) * (j + (ny + 1) * k)

    for k in range(nk):
        z = H * k / nz if nz else 0.0
        for j in range(ny + 1):
            y = W * j / ny
            for i in range(nx + 1):
                f.write(f"{nid(i, j, k)},{L * i / nx:.9g},{y:.9g},{z:.9g}\n")
    last = nid(nx, ny, nk - 1)
    ja, jb = last + 1, last + 2
    zc = H / 2 if nz else 0.0
    f.write(f"{ja},0,{W / 2},{zc}\n{jb},{L},{W / 2},{zc}\n")
    e = 0
    if kind == "S4":
        f.write("*ELEMENT, TYPE=S4, ELSET=LINK\n")
        for j in range(ny):
            for i in range(nx):
                e += 1
                f.write(f"{e},{nid(i, j)},{nid(i + 1, j)},{nid(i + 1, j + 1)},{nid(i, j + 1)}\n")
    else:
        f.write("*ELEMENT, TYPE=C3D8, ELSET=LINK\n")
        for k in range(nz):
            for j in range(ny):
                for i in range(nx):
                    e += 1
                    n = [nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j + 1, k), nid(i, j + 1, k),
                         nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1),
                         nid(i, j + 1, k + 1)]
                    f.write(f"{e}," + ",".join(map(str, n)) + "\n")
    for name, i in (("RING_A", 0), ("RING_B", nx)):
        f.write(f"*NSET, NSET={name}\n")
        ids = [nid(i, j, k) for k in range(nk) for j in range(ny + 1)]
        for s in range(0, len(ids), 16):
            f.write(",".join(map(str, ids[s:s + 16])) + "\n")
    f.write(f"*NSET, NSET=JA\n{ja}\n*NSET, NSET=JB\n{jb}\n")
    f.write(f"*RIGID BODY, NSET=RING_A, REF NODE={ja}\n*RIGID BODY, NSET=RING_B, REF NODE={jb}\n")
    f.write("*MATERIAL, NAME=STEEL\n*ELASTIC\n2.1e11, 0.3\n*DENSITY\n7850\n")
    if kind == "S4":
        f.write(f"*SHELL SECTION, ELSET=LINK, MATERIAL=STEEL\n{t}\n")
    else:
        f.write("*SOLID SECTION, ELSET=LINK, MATERIAL=STEEL\n")
