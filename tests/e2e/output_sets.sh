#!/bin/sh
# Outputs as sets and outputs checked first: assemble --mtx writes a
# manifest last and a folder whose files do not match it is refused (a kill
# between K.mtx and M.mtx left a mix that modes read); reduce and assemble
# find an output they cannot write before they read or compute anything.
# Usage: output_sets.sh FLEXCMS DATA_DIR
FX=$1
DATA=$2
. "$(dirname "$0")/lib.sh"
inp=$DATA/studies/seed001/coupler.inp

# Two different models' matrices; K of one beside M of the other.
sed 's/^2770.0$/5540.0/' "$inp" > "$tmp/heavy.inp"
cmp -s "$inp" "$tmp/heavy.inp" && fail "the second model is not different"
status 0 "$FX" assemble -q "$inp" --mtx "$tmp/a"
status 0 "$FX" assemble -q "$tmp/heavy.inp" --mtx "$tmp/b"
[ -s "$tmp/a/manifest.txt" ] || fail "no manifest.txt"
status 0 "$FX" modes -q "$tmp/a" -n 4
cp "$tmp/b/M.mtx" "$tmp/a/M.mtx"
expect_status 1 "a mixed matrix set" "$FX" modes -q "$tmp/a" -n 4
expect_in "$tmp/err" "M.mtx: input/output error: does not match" "the mixed set is refused"
# the same set written again is whole
status 0 "$FX" assemble -q "$inp" --mtx "$tmp/a"
status 0 "$FX" modes -q "$tmp/a" -n 4

# Temporaries a killed writer left (NAME.tmp.PID.XXXXXX) go on the next
# write of the set; a running writer's stay (they stayed before).
sh -c 'exit 0' & dead=$!
wait $dead
touch "$tmp/a/K.mtx.tmp.$dead.abcdef" "$tmp/a/M.mtx.tmp.$$.ghijkl"
status 0 "$FX" assemble -q "$inp" --mtx "$tmp/a"
[ -e "$tmp/a/K.mtx.tmp.$dead.abcdef" ] && fail "assemble --mtx left a dead writer's temporary"
[ -e "$tmp/a/M.mtx.tmp.$$.ghijkl" ] || fail "assemble --mtx removed a live writer's temporary"

# An output that cannot be written is found before the model is read.
expect_status 1 "reduce: unwritable -o" "$FX" reduce "$tmp/missing.inp" -i A,B -n 2 \
    -o "$tmp/no/such/body.h5"
expect_in "$tmp/err" "no/such/body.h5" "reduce names its output first"
expect_status 1 "assemble: unwritable --vtu" "$FX" assemble "$tmp/missing.inp" \
    --vtu "$tmp/no/such/mesh.vtu"
expect_in "$tmp/err" "no/such/mesh.vtu" "assemble names its output first"
expect_status 1 "assemble: unwritable --mtx" "$FX" assemble "$tmp/missing.inp" \
    --mtx "$tmp/no/such"
expect_in "$tmp/err" "no/such" "assemble names its matrix folder first"
grep -q "missing.inp" "$tmp/err" && fail "assemble read the model before checking --mtx"

# simulate -o: manifest.txt last, over history, plot, animation and frames;
# removed when a run starts, so a killed run leaves no set.
cp "$DATA/studies/seed001/fourbar.yaml" "$inp" "$tmp/"
status 0 "$FX" reduce -q "$tmp/coupler.inp" -i A,B -n 4 --recover all -o "$tmp/coupler.h5"
status 0 "$FX" simulate -q --t-end 0.02 "$tmp/fourbar.yaml" -o "$tmp/sim"
/usr/bin/python3 - "$tmp/sim" <<'PY' || fails=$((fails + 1))
import os, sys
d = sys.argv[1]
def fnv(path):
    h = 0xcbf29ce484222325
    for b in open(path, "rb").read():
        h = ((h ^ b) * 0x100000001b3) & 0xffffffffffffffff
    return h
rows = [l.split(" ", 1) for l in open(d + "/manifest.txt").read().splitlines()]
names = [n for _, n in rows]
ok = all(int(h, 16) == fnv(os.path.join(d, n)) for h, n in rows)
frames = sorted("frames/" + f for f in os.listdir(d + "/frames"))
ok &= "history.csv" in names and "animation.pvd" in names and sorted(
    n for n in names if n.startswith("frames/")) == frames and len(frames) > 1
print("manifest: %d files, %d frames, hashes %s" % (len(names), len(frames), "match" if ok else "DIFFER"))
sys.exit(0 if ok else 1)
PY
"$FX" simulate -q --t-end 100 "$tmp/fourbar.yaml" -o "$tmp/sim" 2>/dev/null &
spid=$!
k=0
while [ -e "$tmp/sim/manifest.txt" ] && [ $k -lt 100 ]; do sleep 0.05; k=$((k + 1)); done
kill -9 $spid 2>/dev/null
wait $spid 2>/dev/null
[ -e "$tmp/sim/manifest.txt" ] && fail "a killed simulate left the old manifest beside new frames"
touch "$tmp/sim/history.csv.tmp.$dead.abcdef" "$tmp/sim/frames/frame_00001.vtu.tmp.$dead.abcdef"
status 0 "$FX" simulate -q --t-end 0.002 "$tmp/fourbar.yaml" -o "$tmp/sim"
ls "$tmp/sim" "$tmp/sim/frames" | grep -q "\.tmp\.$dead\." && fail "simulate -o left a dead writer's temporary"

finish output_sets
