#!/bin/sh
# flexcms compare on a free beam deck: Rayleigh-Ritz bounds, MAC, the sweep
# converging, the SVG plot, and command-line errors.
# Usage: e2e_compare.sh FLEXCMS DATA_DIR
FX=$1
DATA=$2
. "$(dirname "$0")/../e2e/lib.sh"
deck=$DATA/beam_free.inp

status 0 "$FX" compare "$deck" -i CLAMP,TIP -n 6 --fix CLAMP --sweep 0,2,4,8,16 \
    --plot "$tmp/conv.svg" --json
/usr/bin/python3 - "$tmp/out" "$tmp/conv.svg" <<'PY' || fail "compare --json checks"
import json, sys, xml.etree.ElementTree as ET
d = json.load(open(sys.argv[1]))
for key in ("full_hz", "reduced_hz", "rel_error", "mac", "sweep"):
    assert key in d, key
full, red, err, mac = d["full_hz"], d["reduced_hz"], d["rel_error"], d["mac"]
assert d["rigid_modes"] == 0 and d["fixed"] == 3
# Rayleigh-Ritz: reduced at or above full; good modes well captured.
for f, r in zip(full, red):
    assert r >= f * (1 - 1e-9), (f, r)
assert err[0] < 1e-4 and all(m > 0.999 for m in mac[:5]), (err, mac)
# The error of each frequency falls as modes are added.
sw = d["sweep"]
assert [s["n_modes"] for s in sw] == [0, 2, 4, 8, 16]
for k in range(3):
    # null: no reduced mode of that shape yet (paired by MAC)
    e = [s["rel_error"][k] for s in sw if s["rel_error"][k] is not None]
    assert all(b <= a * (1 + 1e-9) for a, b in zip(e, e[1:])), e
svg = ET.parse(sys.argv[2]).getroot()
assert svg.tag.endswith("svg") and len(svg.findall("{http://www.w3.org/2000/svg}polyline")) >= 3
PY
status 0 "$FX" compare "$deck" -i CLAMP,TIP -n 4
grep -q "(rigid)" "$tmp/out" || fail "free model: rigid modes labelled"
grep -q "mode        full Hz     reduced Hz" "$tmp/out" || fail "table header"

status 1 "$FX" compare "$deck" -i CLAMP,TIP -n 4 --fix MID
grep -q "is not an interface DOF" "$tmp/err" || fail "--fix off the interface: message"
# RBE3 joint nodes (*DISTRIBUTING COUPLING) as interface and as --fix: the
# same constraint in both models, so the bounds hold; DOF-level selections.
rbe3=$DATA/bar_rbe3.inp
status 0 "$FX" compare "$rbe3" -i JA,JB -n 8 --fix JA --json
/usr/bin/python3 - "$tmp/out" <<'PY' || fail "compare RBE3 joints: bounds"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["rigid_modes"] == 0 and d["fixed"] == 6, d
full, red, mac = d["full_hz"], d["reduced_hz"], d["mac"]
for f, r in zip(full, red):
    assert r >= f * (1 - 1e-9), (f, r)
assert d["rel_error"][0] < 1e-4 and all(m > 0.999 for m in mac[:6]), d
PY
status 0 "$FX" reduce "$rbe3" -i JA:1,2,3,JB -n 4 -o "$tmp/rbe3.h5"
grep -q "9 interface DOFs on 2 nodes" "$tmp/out" || fail "RBE3 joint DOF-level interface"
status 2 "$FX" compare "$deck" -i CLAMP,TIP -n 4 --plot "$tmp/x.svg"
status 2 "$FX" compare "$deck" -i CLAMP,TIP
status 2 "$FX" compare "$deck" -i CLAMP,TIP -n 4 --sweep 1,x
# 300 --fix options (more than 64 were refused) and a sweep of 40 counts
# in 600 bytes (more than 32 counts or 511 bytes were refused or cut)
set --
k=0
while [ $k -lt 300 ]; do set -- "$@" --fix CLAMP; k=$((k + 1)); done
sw=0000000000000000000000000000000000000000000000000000000000000000000000000000000000000000002
k=0
while [ $k -lt 39 ]; do sw="$sw,0000000000002"; k=$((k + 1)); done
status 0 "$FX" compare "$deck" -i CLAMP,TIP -n 4 "$@" --sweep "$sw" --json
/usr/bin/python3 - "$tmp/out" <<'PY' || fail "300 --fix and a 40-count sweep"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["fixed"] == 3 and len(d["sweep"]) == 40, (d["fixed"], len(d["sweep"]))
PY
# and flexcms modes: the same 300 --fix (node sets; more than 64 were refused)
status 0 "$FX" modes "$deck" -n 3 "$@" --json
expect_in "$tmp/out" '"modes":3' "modes with 300 --fix"
finish e2e_compare
