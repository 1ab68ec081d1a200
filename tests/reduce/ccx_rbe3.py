"""RBE3 joint nodes against CalculiX *DISTRIBUTING COUPLING on the same deck:
a C3D20 bar (0.3 x 0.05 x 0.04 m, 6 x 2 x 2 elements), its end faces tied
to reference nodes 1001 and 1002, the translations of 1001 fixed (CalculiX's
distributing coupling constrains the reference translations: three rigid
rotations remain in both).  The full-model frequencies of `flexcms compare`
must equal CalculiX's to its printed 7 digits, and the reduced ones (joint
nodes as the interface, the same DOFs fixed) bound them from above.
Usage: ccx_rbe3.py CCX FLEXCMS WORKDIR"""
import json
import os
import re
import subprocess
import sys

ccx, fx, work = sys.argv[1:4]
os.makedirs(work, exist_ok=True)
NX, NY, NZ = 6, 2, 2
A, B, C = 0.3, 0.05, 0.04
ids, nodes = {}, []
for k in range(2 * NZ + 1):
    for j in range(2 * NY + 1):
        for i in range(2 * NX + 1):
            if i % 2 + j % 2 + k % 2 <= 1:
                ids[(i, j, k)] = len(ids) + 1
                nodes.append(f"{len(ids)}, {A * i / (2 * NX):.9g}, {B * j / (2 * NY):.9g}, "
                             f"{C * k / (2 * NZ):.9g}")
els = []
for k in range(NZ):
    for j in range(NY):
        for i in range(NX):
            I, J, K = 2 * i, 2 * j, 2 * k
            c = [(I, J, K), (I + 2, J, K), (I + 2, J + 2, K), (I, J + 2, K),
                 (I, J, K + 2), (I + 2, J, K + 2), (I + 2, J + 2, K + 2), (I, J + 2, K + 2)]
            m = [(I + 1, J, K), (I + 2, J + 1, K), (I + 1, J + 2, K), (I, J + 1, K),
                 (I + 1, J, K + 2), (I + 2, J + 1, K + 2), (I + 1, J + 2, K + 2),
                 (I, J + 1, K + 2), (I, J, K + 1), (I + 2, J, K + 1), (I + 2, J + 2, K + 1),
                 (I, J + 2, K + 1)]
            els.append([ids[p] for p in c + m])
face = {s: [v for (i, j, k), v in ids.items() if i == (0 if s == "A" else 2 * NX)] for s in "AB"}


def chunks(v):
    return [", ".join(map(str, v[s:s + 8])) for s in range(0, len(v), 8)]


def deck(for_ccx):
    L = ["*NODE"] + nodes + [f"1001, 0, {B / 2}, {C / 2}", f"1002, {A}, {B / 2}, {C / 2}",
                             "*ELEMENT, TYPE=C3D20, ELSET=BAR"]
    for e, el in enumerate(els, 1):
        L += [f"{e}, " + ", ".join(map(str, el[:10])) + ",", ", ".join(map(str, el[10:]))]
    for s in "AB":
        L += [f"*NSET, NSET=FACE_{s}"] + chunks(face[s]) + [f"*NSET, NSET=J{s}",
                                                          "1001" if s == "A" else "1002"]
    for s, ref in (("A", 1001), ("B", 1002)):
        if for_ccx:
            L += [f"*ELEMENT, TYPE=DCOUP3D, ELSET=D{s}", f"{ref + 8000}, {ref}",
                  f"*DISTRIBUTING COUPLING, ELSET=D{s}", f"FACE_{s}, 1"]
        else:
            L += [f"*DISTRIBUTING COUPLING, REF NODE={ref}", f"FACE_{s}, 1"]
    L += ["*MATERIAL, NAME=STEEL", "*ELASTIC", "2.1e11, 0.3", "*DENSITY", "7800",
          "*SOLID SECTION, ELSET=BAR, MATERIAL=STEEL"]
    if for_ccx:
        L += ["*BOUNDARY", "1001, 1, 3", "*STEP", "*FREQUENCY", "12", "*END STEP"]
    return "\n".join(L) + "\n"


open(os.path.join(work, "bar20.inp"), "w").write(deck(True))
open(os.path.join(work, "bar20_fx.inp"), "w").write(deck(False))
subprocess.run([ccx, "bar20"], cwd=work, check=True, capture_output=True)
dat = open(os.path.join(work, "bar20.dat")).read()
block = dat.split("E I G E N V A L U E   O U T P U T")[1]
hz = [float(r.group(1)) for r in
      re.finditer(r"^\s+\d+\s+\S+\s+\S+\s+(\S+)\s+\S+\s*$", block, re.M)][:12]
p = subprocess.run([fx, "compare", "-q", "--json", os.path.join(work, "bar20_fx.inp"),
                    "-i", "JA,JB", "-n", "40", "--fix", "JA:1,2,3"],
                   capture_output=True, text=True, check=True)
d = json.loads(p.stdout)
full, red = d["full_hz"], d["reduced_hz"]
assert d["rigid_modes"] == 3, d["rigid_modes"]
worst = 0
for k in range(3, 12):
    worst = max(worst, abs(full[k] - hz[k]) / hz[k])
    assert red[k] >= full[k] * (1 - 1e-9), (k, red[k], full[k])
print("CalculiX", hz[3:12])
print("flexcms ", full[3:12])
print(f"largest relative difference {worst:.1e}")
assert worst < 2e-6, worst
