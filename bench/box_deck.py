#!/usr/bin/python3
"""CalculiX deck of the seed 002 upper-arm box: a thin-walled box beam,
600 mm long, 100 x 140 mm outside, 5 mm wall, aluminium (E 70 GPa, nu 0.33,
rho 2700 kg/m^3), clamped at x = 0, meshed with S8R shells on the wall's
mid-surface (95 x 135 mm).  Units mm, t, s, N (frequencies in Hz).

Usage: box_deck.py H OUT.inp [--matrices]
  H           target element size in mm
  --matrices  write *FREQUENCY,MATRIXSTORAGE (CalculiX writes K and M as
              OUT.sti / OUT.mas and the DOF map as OUT.dof, then stops)
"""
import sys


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    h = float(sys.argv[1])
    out = sys.argv[2]
    matrices = "--matrices" in sys.argv[3:]
    L, B, D = 600.0, 95.0, 135.0
    nx = max(1, round(L / h))
    ny = max(1, round(B / h))
    nz = max(1, round(D / h))
    nper = 2 * (ny + nz)                    # elements around the perimeter
    # Perimeter stations in half-element steps, counter-clockwise.
    sides = [((-B / 2, -D / 2), (B / 2, -D / 2), ny), ((B / 2, -D / 2), (B / 2, D / 2), nz),
             ((B / 2, D / 2), (-B / 2, D / 2), ny), ((-B / 2, D / 2), (-B / 2, -D / 2), nz)]
    ring = []
    for (y0, z0), (y1, z1), ne in sides:
        for k in range(2 * ne):
            t = k / (2.0 * ne)
            ring.append((y0 + t * (y1 - y0), z0 + t * (z1 - z0)))
    nring = len(ring)                        # = 2 nper
    ids = {}
    lines = ["*HEADING", "seed 002 box arm, S8R, h = %g mm" % h, "*NODE"]
    nid = 0
    for i in range(2 * nx + 1):
        x = L * i / (2 * nx)
        for j in range(nring):
            if i % 2 and j % 2:
                continue                     # no centre node in S8
            nid += 1
            ids[i, j] = nid
            lines.append("%d, %.9g, %.9g, %.9g" % (nid, x, ring[j][0], ring[j][1]))
    lines.append("*ELEMENT, TYPE=S8R, ELSET=EALL")
    eid = 0
    for ex in range(nx):
        for ep in range(nper):
            i, j = 2 * ex, 2 * ep
            J = lambda q: q % nring
            n = [ids[i, J(j)], ids[i, J(j + 2)], ids[i + 2, J(j + 2)], ids[i + 2, J(j)],
                 ids[i, J(j + 1)], ids[i + 1, J(j + 2)], ids[i + 2, J(j + 1)], ids[i + 1, J(j)]]
            eid += 1
            lines.append("%d, %s" % (eid, ", ".join(map(str, n))))
    lines.append("*NSET, NSET=CLAMP")
    clamp = [ids[0, j] for j in range(nring)]
    for k in range(0, len(clamp), 8):
        lines.append(", ".join(map(str, clamp[k:k + 8])))
    lines += ["*MATERIAL, NAME=AL", "*ELASTIC", "70000., 0.33", "*DENSITY", "2.7e-9",
              "*SHELL SECTION, ELSET=EALL, MATERIAL=AL", "5.",
              "*BOUNDARY", "CLAMP, 1, 6", "*STEP"]
    lines += ["*FREQUENCY, MATRIXSTORAGE", "20"] if matrices else ["*FREQUENCY", "20"]
    lines += ["*END STEP"]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("%s: %d nodes, %d S8R elements (nx %d, ny %d, nz %d), %d shell DOFs"
          % (out, nid, eid, nx, ny, nz, 6 * (nid - len(clamp))))


main()
