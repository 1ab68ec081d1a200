#!/usr/bin/python3
"""CalculiX deck of the free seed 002 box (600 mm, 95 x 135 mm mid-surface,
5 mm wall, aluminium) meshed with S4 shells, with node sets END_A and END_B
holding its two end rings: the large-interface case of the reduction
benchmark (`flexcms reduce OUT.inp -i END_A,END_B -n 30`).  At H = 2.875 mm
it has 201,600 DOFs and a 1920-DOF interface; at H = 5.75 mm 50,400 and 960.

Usage: ring_box.py H OUT.inp
"""
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    h, out = float(sys.argv[1]), sys.argv[2]
    L, B, D = 600.0, 95.0, 135.0
    nx, ny, nz = max(1, round(L / h)), max(1, round(B / h)), max(1, round(D / h))
    sides = [((-B / 2, -D / 2), (B / 2, -D / 2), ny), ((B / 2, -D / 2), (B / 2, D / 2), nz),
             ((B / 2, D / 2), (-B / 2, D / 2), ny), ((-B / 2, D / 2), (-B / 2, -D / 2), nz)]
    ring = [(y0 + k / ne * (y1 - y0), z0 + k / ne * (z1 - z0))
            for (y0, z0), (y1, z1), ne in sides for k in range(ne)]
    nr = len(ring)
    nid = lambda i, j: 1 + i * nr + j % nr
    lines = ["*HEADING", "free ring box, S4, h = %g mm" % h, "*NODE"]
    for i in range(nx + 1):
        for j in range(nr):
            lines.append("%d, %.9g, %.9g, %.9g" % (nid(i, j), L * i / nx, ring[j][0], ring[j][1]))
    lines.append("*ELEMENT, TYPE=S4, ELSET=EALL")
    for i in range(nx):
        for j in range(nr):
            lines.append("%d, %d, %d, %d, %d" % (1 + i * nr + j, nid(i, j), nid(i, j + 1),
                                                 nid(i + 1, j + 1), nid(i + 1, j)))
    for name, i in (("END_A", 0), ("END_B", nx)):
        lines.append("*NSET, NSET=%s" % name)
        ids = [nid(i, j) for j in range(nr)]
        lines += [", ".join(map(str, ids[k:k + 8])) for k in range(0, nr, 8)]
    lines += ["*MATERIAL, NAME=AL", "*ELASTIC", "70000., 0.33", "*DENSITY", "2.7e-9",
              "*SHELL SECTION, ELSET=EALL, MATERIAL=AL", "5."]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("%s: %d nodes, %d S4 elements, %d DOFs, interface %d DOFs"
          % (out, (nx + 1) * nr, nx * nr, 6 * (nx + 1) * nr, 12 * nr))


main()
