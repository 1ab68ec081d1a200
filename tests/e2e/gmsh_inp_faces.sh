#!/bin/sh
# gmsh's own Abaqus export of a tet10 volume with physical surfaces writes
# the surfaces' triangles as CPS6 beside the C3D10: flexcms ignores those
# lower-dimensional elements without a section, with one warning, and
# keeps their element sets as node sets (the bores), as the .msh reader
# does.  The deck must give the model of the .msh of the same geometry:
# its mass rho (L B T - 2 pi RB^2 T) to 1e-3 (curved bores, h = 0.02), the
# same elastic frequencies to 1e-9 (the six rigid-body ones are round-off,
# below 0.01 Hz) and the same reduced body.
# Usage: gmsh_inp_faces.sh FLEXCMS GMSH LINK.GEO
FX=$1
GMSH=$2
geo=$3
. "$(dirname "$0")/lib.sh"

sec=LINK:solid:E=210e9,nu=0.3,rho=7850
"$GMSH" -3 -setnumber h 0.02 -format inp "$geo" -o "$tmp/link.inp" >"$tmp/gmsh.log" 2>&1 ||
    { fail "gmsh -format inp"; cat "$tmp/gmsh.log"; }
"$GMSH" -3 -setnumber h 0.02 -format msh41 "$geo" -o "$tmp/link.msh" >"$tmp/gmsh.log" 2>&1 ||
    { fail "gmsh -format msh41"; cat "$tmp/gmsh.log"; }
grep -q 'type=CPS6' "$tmp/link.inp" || fail "gmsh wrote no CPS6 faces: the test tests nothing"

status 0 "$FX" assemble --json "$tmp/link.inp" --section "$sec"
[ "$(grep -c 'lower-dimensional elements without a section ignored' "$tmp/err")" = 1 ] ||
    { fail "not one warning about the faces"; cat "$tmp/err"; }
expect_in "$tmp/err" "node sets from their element sets: .*BORE_A, BORE_B" "bores as node sets"
/usr/bin/python3 - "$tmp/out" <<'P' || fail "mass of the .inp"
import json, math, sys
d = json.load(open(sys.argv[1]))
L, B, T, RB = 0.3, 0.04, 0.02, 0.01
want = 7850 * (L * B * T - 2 * math.pi * RB**2 * T)
got = d["mass"][0]
print("mass", got, "want", want)
sys.exit(abs(got - want) > 1e-3 * want)
P
for f in inp msh; do
    status 0 "$FX" modes --json -n 10 "$tmp/link.$f" --section "$sec"
    cp "$tmp/out" "$tmp/modes_$f.json"
    status 0 "$FX" reduce --json "$tmp/link.$f" --section "$sec" --joint A=BORE_A \
        --joint B=BORE_B -i A,B -n 4 -o "$tmp/$f.h5"
    cp "$tmp/out" "$tmp/reduce_$f.json"
done
/usr/bin/python3 - "$tmp" <<'P' || fail ".inp and .msh differ"
import json, sys
t = sys.argv[1]
def close(a, b, what):
    ok = len(a) == len(b) and all(abs(x - y) <= 1e-9 * abs(y) or max(abs(x), abs(y)) < 1e-2
                                  for x, y in zip(a, b))
    print(what, a, b) if not ok else None
    return ok
mi, mm = (json.load(open(f"{t}/modes_{f}.json")) for f in ("inp", "msh"))
ri, rm = (json.load(open(f"{t}/reduce_{f}.json")) for f in ("inp", "msh"))
ok = close(mi["frequencies_hz"], mm["frequencies_hz"], "modes")
ok &= close(ri["freq_hz"], rm["freq_hz"], "reduce") and close([ri["mass"]], [rm["mass"]], "mass")
ok &= ri["ndof_full"] == rm["ndof_full"]
sys.exit(not ok)
P
finish gmsh_inp_faces
