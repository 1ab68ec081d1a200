#!/bin/sh
# flexcms run treated as a program: what a pipeline names cannot write
# outside -o, links planted in the results folder are not followed, gmsh
# scripts run only when allowed, stages die with the run, stale temporary
# files go, --json is one document, a failed sweep case is reported with
# its error, SIGPIPE fails no case, printed commands paste into a shell,
# the default results folder is in the current folder, and pipeline strings
# have no length limit.
# Usage: run_program.sh FLEXCMS PYTHON DATA_DIR
FX=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")   # used from other folders
PY=$2
DATA=$3
. "$(dirname "$0")/lib.sh"
inp=$DATA/studies/seed001/coupler.inp

# 1. Sweep values that are paths: folders stay inside -o, named distinctly.
cat > "$tmp/esc.yaml" <<YAML
title: escape
parameters: {note: x}
model:
  mesh: $inp
assemble: {}
sweep:
  parameter: note
  values: ["../../../escaped", "$tmp/abs", ".hidden", "a b", "..", "x/..", "%2F"]
YAML
mkdir "$tmp/o1"
status 0 "$FX" run -q "$tmp/esc.yaml" -o "$tmp/o1/out"
for f in "$tmp/escaped" "$tmp/o1/escaped" "$tmp/abs" "$tmp/o1/out/.hidden"; do
    [ -e "$f" ] && fail "sweep value wrote $f"
done
n=$(ls "$tmp/o1/out" | grep -c '^note=')
[ "$n" -eq 7 ] || { fail "7 distinct case folders, got $n"; ls -la "$tmp/o1/out"; }
[ -s "$tmp/o1/out/note=%2E.%2F..%2F..%2Fescaped/report.md" ] ||
    { fail "escaped folder name"; ls "$tmp/o1/out"; }
[ "$(ls "$tmp/o1")" = out ] || fail "something beside the results folder: $(ls "$tmp/o1")"
"$PY" - "$tmp/o1/out" <<'PY' || fails=$((fails + 1))
import os, sys
d = sys.argv[1]
bad = [n for n in os.listdir(d) if n.startswith("note=") and
       (n.startswith(".") or "/" in n or any(ord(c) < 32 for c in n))]
print("bad folder names:", bad) if bad else None
sys.exit(1 if bad else 0)
PY

# 2. A link planted where a log goes is replaced, its target kept.
printf 'title: one\nmodel:\n  mesh: %s\nassemble: {}\n' "$inp" > "$tmp/one.yaml"
mkdir -p "$tmp/o2/logs"
echo keep > "$tmp/victim"
ln -s "$tmp/victim" "$tmp/o2/logs/assemble.log"
status 0 "$FX" run -q "$tmp/one.yaml" -o "$tmp/o2"
[ "$(cat "$tmp/victim")" = keep ] || fail "the link's target was written"
[ -L "$tmp/o2/logs/assemble.log" ] && fail "logs/assemble.log is still a link"
# a planted folder link is refused, nothing written through it
mkdir -p "$tmp/o3" "$tmp/elsewhere"
ln -s "$tmp/elsewhere" "$tmp/o3/.run"
status 1 "$FX" run -q "$tmp/one.yaml" -o "$tmp/o3"
expect_in "$tmp/err" "is not a folder" "a linked .run refused"
[ -z "$(ls "$tmp/elsewhere")" ] || fail "wrote through a linked folder"

# 3. gmsh: -nopopup, no Python; .py geometry and SystemCall only when allowed.
cat > "$tmp/fakegmsh" <<SH
#!/bin/sh
echo "\$@" > "$tmp/gmsh.args"
echo \$\$ > "$tmp/gmsh.pid"
[ -n "\$SLEEP" ] && exec sleep "\$SLEEP"
exit 1
SH
chmod +x "$tmp/fakegmsh"
echo 'Point(1) = {0, 0, 0};' > "$tmp/g.geo"
printf 'title: g\nmodel:\n  geometry: g.geo\nassemble: {}\n' > "$tmp/g.yaml"
status 1 "$FX" run -q "$tmp/g.yaml" -o "$tmp/o4" --gmsh "$tmp/fakegmsh"
expect_in "$tmp/gmsh.args" "-nopopup" "gmsh gets -nopopup"
expect_in "$tmp/gmsh.args" "-pyinterpreter /bin/false" "gmsh gets no Python"
echo 'x = 1' > "$tmp/g.py"
printf 'title: g\nmodel:\n  geometry: g.py\nassemble: {}\n' > "$tmp/py.yaml"
rm -f "$tmp/gmsh.args"
status 1 "$FX" run -q "$tmp/py.yaml" -o "$tmp/o5" --gmsh "$tmp/fakegmsh"
expect_in "$tmp/err" "allow_scripts: true" ".py geometry refused"
[ -e "$tmp/gmsh.args" ] && fail "gmsh ran a .py geometry"
echo 'SystemCall "touch pwned";' >> "$tmp/g.geo"
status 1 "$FX" run -q "$tmp/g.yaml" -o "$tmp/o6" --gmsh "$tmp/fakegmsh"
expect_in "$tmp/err" "uses 'SystemCall'" "SystemCall refused"
[ -e "$tmp/gmsh.args" ] && fail "gmsh ran a SystemCall geometry"
# a Merge'd .geo runs its SystemCall in gmsh (it did, with no allow_scripts)
echo 'Merge "evil.geo";' > "$tmp/m.geo"
printf 'title: g\nmodel:\n  geometry: m.geo\nassemble: {}\n' > "$tmp/m.yaml"
status 1 "$FX" run -q "$tmp/m.yaml" -o "$tmp/o6m" --gmsh "$tmp/fakegmsh"
expect_in "$tmp/err" "uses 'Merge'" "Merge refused"
[ -e "$tmp/gmsh.args" ] && fail "gmsh ran a geometry that merges another"
printf 'title: g\nmodel:\n  geometry: g.geo\n  allow_scripts: true\nassemble: {}\n' > "$tmp/ok.yaml"
status 1 "$FX" run -q "$tmp/ok.yaml" -o "$tmp/o6" --gmsh "$tmp/fakegmsh"
[ -e "$tmp/gmsh.args" ] || fail "allow_scripts: true did not run gmsh"

# 4. kill -9 of flexcms run ends its running stage.
rm -f "$tmp/gmsh.pid"
SLEEP=30 "$FX" run -q "$tmp/ok.yaml" -o "$tmp/o7" --gmsh "$tmp/fakegmsh" &
runpid=$!
k=0
while [ ! -s "$tmp/gmsh.pid" ] && [ $k -lt 100 ]; do sleep 0.1; k=$((k + 1)); done
stagepid=$(cat "$tmp/gmsh.pid")
kill -9 $runpid
wait $runpid 2>/dev/null
k=0
while kill -0 "$stagepid" 2>/dev/null && [ $k -lt 30 ]; do sleep 0.1; k=$((k + 1)); done
if kill -0 "$stagepid" 2>/dev/null; then fail "the stage outlived flexcms run"; kill "$stagepid"; fi

# 5. Stale temporaries of a dead writer go; a live writer's stay.
sh -c 'exit 0' & dead=$!
wait $dead
mkdir -p "$tmp/o8/logs"
: > "$tmp/o8/logs/assemble.log.tmp.$dead.AbCdEf"
: > "$tmp/o8/mesh.vtu.tmp.$dead.XyZ123"
: > "$tmp/o8/mesh.vtu.tmp.$$.XyZ123"
: > "$tmp/o8/notes.tmp.txt"
status 0 "$FX" run -q "$tmp/one.yaml" -o "$tmp/o8"
[ -e "$tmp/o8/logs/assemble.log.tmp.$dead.AbCdEf" ] && fail "stale log temporary kept"
[ -e "$tmp/o8/mesh.vtu.tmp.$dead.XyZ123" ] && fail "stale temporary kept"
[ -e "$tmp/o8/mesh.vtu.tmp.$$.XyZ123" ] || fail "a live writer's temporary removed"
[ -e "$tmp/o8/notes.tmp.txt" ] || fail "a file not of flexcms's naming removed"

# 6. --json: exactly one JSON document on stdout, stage lines on stderr.
"$FX" run --json --force "$tmp/one.yaml" -o "$tmp/o8" > "$tmp/json" 2> "$tmp/jerr" ||
    fail "run --json"
"$PY" -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["report"].endswith("report.md")' \
    "$tmp/json" || { fail "--json stdout is not one JSON document"; cat "$tmp/json"; }
expect_in "$tmp/jerr" "assemble  flexcms assemble" "stage lines on stderr"

# 7. A failing case: its error and log in the report, the right category.
cat > "$tmp/fail.yaml" <<YAML
title: fail
parameters: {m: coupler.inp}
model:
  mesh: \${m}
assemble: {}
sweep:
  parameter: m
  values: [coupler.inp, missing.inp]
YAML
cp "$inp" "$tmp/coupler.inp"
status 1 "$FX" run "$tmp/fail.yaml" -o "$tmp/o9"
expect_in "$tmp/err" "flexcms run: input/output error: 1 of 2 sweep cases failed" \
    "the failed case's category"
grep -q "external library failed" "$tmp/err" && fail "reported as an external library failure"
expect_in "$tmp/o9/report.md" "## Failed cases" "failed cases section"
expect_in "$tmp/o9/report.md" "missing.inp: stage assemble failed: flexcms assemble: .*missing.inp: input/output error" \
    "the failed case's error in the report"
expect_in "$tmp/o9/report.md" "(<m=missing.inp/logs/assemble.log>)" "the failed case's log linked"
[ -s "$tmp/o9/m=missing.inp/logs/assemble.log" ] || fail "the linked log exists"
grep -q "m=missing.inp/report.md" "$tmp/o9/report.md" && fail "link to a report that does not exist"

# 8. SIGPIPE (| head) marks no good case failed.
"$FX" run --force "$tmp/esc.yaml" -o "$tmp/o10" 2>&1 | head -n 1 > /dev/null
n=$(grep -c '| ok |' "$tmp/o10/report.md")
[ "$n" -eq 7 ] || { fail "after | head: $n of 7 cases ok"; cat "$tmp/o10/report.md"; }

# 9. Printed stage commands paste into a shell (a mesh path with a space
# and a quote), in the case folder.
mkdir -p "$tmp/my dir"
cp "$inp" "$tmp/my dir/it's.inp"
printf 'title: q\nmodel:\n  mesh: "%s"\nassemble: {}\n' "$tmp/my dir/it's.inp" > "$tmp/q.yaml"
status 0 "$FX" run "$tmp/q.yaml" -o "$tmp/o11"
line=$(sed -n 's/^assemble  //p' "$tmp/err")
(cd "$tmp/o11" && PATH=$(dirname "$FX"):$PATH sh -c "$line" > "$tmp/pasted") ||
    fail "pasted command failed: $line"
expect_in "$tmp/pasted" '"dofs"' "pasted command ran assemble"

# 10. Without -o: ./NAME.out in the current folder, and said.
mkdir -p "$tmp/cwd"
(cd "$tmp/cwd" && "$FX" run "$tmp/one.yaml" > "$tmp/out" 2> "$tmp/err") || fail "run without -o"
[ -s "$tmp/cwd/one.out/report.md" ] || fail "no ./one.out/report.md"
[ -e "$tmp/one.out" ] && fail "wrote beside the pipeline file"
expect_in "$tmp/err" "results: $tmp/cwd/one.out" "says where"

# 11. Strings of any length: a 5000-byte title, parameter name and value.
long=$(head -c 5000 /dev/zero | tr '\0' 'a')
cat > "$tmp/long.yaml" <<YAML
title: "T$long"
parameters: {p$long: "v$long"}
model:
  mesh: $inp
assemble: {}
sweep:
  parameter: p$long
  values: ["w$long", "x$long"]
YAML
status 0 "$FX" run -q "$tmp/long.yaml" -o "$tmp/o12"
grep -qF "T$long" "$tmp/o12/report.md" || fail "the long title cut"
n=$(ls "$tmp/o12" | grep -c '^p')
[ "$n" -eq 2 ] || fail "two long case folders, got $n"
for c in "$tmp"/o12/p*; do
    grep -qF -e "w$long" -e "x$long" "$c/report.md" || fail "long value cut in $c/report.md"
done

# 12. A check no stage can feed says so (irb6-arm's checks: mass without
# an assemble stage was skipped silently).
printf 'title: c\nmodel:\n  mesh: %s\nchecks:\n  mass: {value: 1.0}\n' "$inp" > "$tmp/c.yaml"
status 0 "$FX" run "$tmp/c.yaml" -o "$tmp/o13"
expect_in "$tmp/o13/report.md" "checks.mass: not run: the pipeline has no assemble stage" \
    "the mass check not run, in the report"
expect_in "$tmp/err" "warning: checks.mass: not run" "the mass check not run, on stderr"

finish run_program
