#!/bin/sh
# flexcms compare pairs full and reduced modes by shape (MAC), not by number.
# A cantilever (L = 1 m, 20 B33 elements, steel) whose two first bending
# modes, in the xy and xz planes, are 0.5 % apart; the interface is the
# clamp (fixed in both models) and the tip's UY only, with one
# fixed-interface mode.  References, independent of the reduction:
# - the xz mode is decoupled from UY, so the fixed-interface mode is the
#   full xz mode itself: its reduced frequency equals the full one;
# - the xy mode is reduced to the static tip-load shape, a cubic that the
#   Hermite beam represents exactly, so its reduced frequency is the
#   Rayleigh quotient sqrt(140 * 3 / 33) sqrt(EI / (rho A L^4)) / (2 pi),
#   1.47 % above the Euler-Bernoulli 1.8751^2 sqrt(EI / (rho A L^4)) / (2 pi):
#   more than the 0.5 % gap, so the reduced modes come in the other order.
# Usage: compare_pairing.sh FLEXCMS
FX=$1
. "$(dirname "$0")/lib.sh"

beam() {            # beam FILE A B: RECT a x b (a along z, b along y)
    {
        echo "*NODE"
        awk 'BEGIN { for (i = 0; i <= 20; i++) printf "%d, %.17g, 0, 0\n", i + 1, i / 20 }'
        echo "*ELEMENT, TYPE=B33, ELSET=BEAM"
        awk 'BEGIN { for (i = 1; i <= 20; i++) printf "%d, %d, %d\n", i, i, i + 1 }'
        printf '*NSET, NSET=CLAMP\n1\n*NSET, NSET=TIP\n21\n'
        printf '*MATERIAL, NAME=STEEL\n*ELASTIC\n2.1e11, 0.3\n*DENSITY\n7850\n'
        printf '*BEAM SECTION, ELSET=BEAM, MATERIAL=STEEL, SECTION=RECT\n%s, %s\n' "$2" "$3"
    } >"$1"
}
check() {           # check JSON A B CASE: the assertions of CASE in python
    /usr/bin/python3 - "$@" <<'PY' || fail "$4: JSON checks"
import json, math, sys
d = json.load(open(sys.argv[1]))
a, b, case = float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
E, rho = 2.1e11, 7850.0
def f(I, c):        # frequency of the EI / (rho A L^4) family, L = 1
    return c / (2 * math.pi) * math.sqrt(E * I / (rho * a * b))
eb, ray = 1.87510407 ** 2, math.sqrt(140 * 3 / 33)
Ixy, Ixz = a * b ** 3 / 12, b * a ** 3 / 12      # bending in xy, xz
full, red, mac, idx = d["full_hz"], d["reduced_hz"], d["mac"], d["reduced_index"]
def near(x, want, rtol, what):
    assert abs(x - want) <= rtol * abs(want), (what, x, want, rtol)
if case == "crossed":
    # full: xy below xz (20 Hermite elements: 1e-6); reduced: the other order
    near(full[0], f(Ixy, eb), 1e-6, "full xy")
    near(full[1], f(Ixz, eb), 1e-6, "full xz")
    assert idx == [2, 1] and d["reordered"] == 2, d
    near(red[0], f(Ixy, ray), 1e-9, "reduced xy: Rayleigh quotient of the cubic")
    near(red[1], full[1], 1e-7, "reduced xz: the full mode (eigensolver tolerance)")
    assert min(mac) > 0.999 and d["mac_low"] == 0, d
elif case == "square":
    # one repeated frequency: any basis of the pair, paired in order
    near(full[0], f(Ixy, eb), 1e-6, "full")
    near(full[1], full[0], 1e-7, "repeated (eigensolver tolerance)")
    assert idx == [1, 2] and d["reordered"] == 0, d
    near(red[0], full[0], 1e-7, "reduced xz: the full mode")
    near(red[1], f(Ixy, ray), 1e-9, "reduced xy: Rayleigh quotient")
    assert min(mac) > 0.999, d
elif case == "missing":
    # the interface has only UZ: no reduced mode bends in xy
    near(full[0], f(Ixy, eb), 1e-6, "full xy")
    near(red[0], f(Ixz, ray), 1e-9, "reduced: xz Rayleigh quotient")
    assert idx == [1] and mac[0] < 1e-9 and d["mac_low"] == 1, d
PY
}

beam "$tmp/crossed.inp" 0.0201 0.02
status 0 "$FX" compare "$tmp/crossed.inp" -i CLAMP,TIP:2 --fix CLAMP -n 1 --json
check "$tmp/out" 0.0201 0.02 crossed
status 0 "$FX" compare "$tmp/crossed.inp" -i CLAMP,TIP:2 --fix CLAMP -n 1
expect_in "$tmp/out" "0.99934      2 \*" "table: the crossed pair marked"
expect_in "$tmp/out" "paired by mode shape (MAC)" "table: the mark explained"

beam "$tmp/square.inp" 0.02 0.02
status 0 "$FX" compare "$tmp/square.inp" -i CLAMP,TIP:2 --fix CLAMP -n 1 --json
check "$tmp/out" 0.02 0.02 square

status 0 "$FX" compare "$tmp/crossed.inp" -i CLAMP,TIP:3 --fix CLAMP -n 0 --json
check "$tmp/out" 0.0201 0.02 missing
status 0 "$FX" compare "$tmp/crossed.inp" -i CLAMP,TIP:3 --fix CLAMP -n 0
expect_in "$tmp/out" "MAC below 0.9" "table: a low MAC explained"
finish compare_pairing
