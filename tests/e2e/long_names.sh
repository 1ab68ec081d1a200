#!/bin/sh
# Names and messages of any length: a body, its point and a joint named
# with 300 characters go through a simulation into history.csv and the
# --json summaries whole (names were refused at 64 characters), and a
# warning quoting a 3000-character expression is printed whole (fx_log cut
# its messages at 1023 bytes).  A sweep case whose stages cannot be made
# keeps its whole error (a 1500-character geometry name) in its
# .run/error.txt and on stderr (cmd_run.c cut it at 1199 bytes), and so
# does a stage that fails (a study naming a 1500-character parameter that
# does not exist: .run/study.error and stderr; run_exec.c cut it too).
# assemble --mtx names a model of a 1200-character path whole in K.mtx and
# M.mtx (cut at 599 bytes), export a body's path whole (cut at 511);
# --section takes a spec of any length, and a
# section and its material a name of any length.
# Usage: long_names.sh FLEXCMS
FX=$1
. "$(dirname "$0")/lib.sh"

long=$(head -c 300 /dev/zero | tr '\0' 'b')
body="B$long"
joint="J$long"
# log(q) is -inf at q = 0 (the joint starts at q = 1): the study reader warns,
# quoting the expression
expr="0*log(q)$(for k in $(seq 400); do printf ' + 0*t*%d' "$k"; done)"
[ ${#expr} -gt 3000 ] || fail "the expression is ${#expr} characters, want > 3000"
cat > "$tmp/s.yaml" <<YAML
title: long names
gravity: [0, -9.81]
ground:
  points: {O: [0, 0]}
bodies:
  - {name: $body, type: rigid, mass: 1, com: [0.5, 0], inertia: 0.1, position: [0, 0],
     angle: 1, points: {O: [0, 0], P: [1, 0]}}
joints:
  - {name: $joint, type: revolute, points: [ground.O, $body.O], angle: 1}
drivers:
  - {joint: $joint, torque: "$expr"}
analysis: {type: transient, t_end: 0.02, step: 1.0e-3}
outputs:
  channels: [angle $joint, position $body.P]
YAML
status 0 "$FX" simulate --json "$tmp/s.yaml" -o "$tmp/o"
grep -qF "\"$joint.angle\"" "$tmp/out" || fail "--json lacks the joint's channel $joint.angle"
grep -qF "\"$body.P.x\"" "$tmp/out" || fail "--json lacks the point's channel"
head -n 2 "$tmp/o/history.csv" | grep -qF "$body.P.y (m)" ||
    fail "history.csv's header lacks $body.P.y (m)"
grep -qF "\"$expr\" is not finite at t = q = qd = 0" "$tmp/err" ||
    { fail "the warning is not whole:"; head -c 300 "$tmp/err"; echo; }
# an error naming the long body keeps the whole name
sed "s/points: \[ground.O, $body.O\]/points: [ground.O, $body.Q]/" "$tmp/s.yaml" > "$tmp/bad.yaml"
status 1 "$FX" simulate "$tmp/bad.yaml" -o "$tmp/o2"
grep -qF "$body.Q" "$tmp/err" || { fail "the error does not name $body.Q whole"; cat "$tmp/err"; }

g=$(head -c 1500 /dev/zero | tr '\0' 'g')
cat > "$tmp/p.yaml" <<YAML
title: a long geometry name
parameters: {g: a}
model: {geometry: "\${g}.geo", gmsh_dim: 1}
assemble: {}
sweep: {parameter: g, values: [$g]}
YAML
status 1 "$FX" run "$tmp/p.yaml" -o "$tmp/r"
grep -qF "$g.geo: input/output error: cannot read the geometry file" "$tmp"/r/g=*/.run/error.txt ||
    fail "the case's .run/error.txt does not hold its whole error"
grep -qF "$g.geo: input/output error: cannot read the geometry file" "$tmp/err" ||
    fail "the case's error on stderr is not whole"
s=$(head -c 1500 /dev/zero | tr '\0' 's')
printf 'title: "${%s}"\n' "$s" > "$tmp/st.yaml"
cat > "$tmp/q.yaml" <<YAML
title: a study naming a long parameter
model: {mesh: $(cd "$(dirname "$0")/../reduce/data" && pwd)/beam_free.inp}
reduce: {interface: [CLAMP, TIP], modes: 2}
simulate: {study: st.yaml}
YAML
status 1 "$FX" run "$tmp/q.yaml" -o "$tmp/q"
grep -qF "\${$s}: no such parameter" "$tmp/q/.run/study.error" ||
    fail "the stage's .run/study.error does not hold its whole error"
grep -qF "\${$s}: no such parameter" "$tmp/err" || fail "the stage's error on stderr is not whole"
grep -qF "\${$s}: no such parameter" "$tmp/q/logs/study.log" ||
    fail "the stage's log does not end with its whole error (cut at 1199 bytes)"
# assemble --mtx: the matrices' comment names the model whole (a
# 1200-character path: the note was cut at 599 bytes, the comment at 1023)
data=$(cd "$(dirname "$0")/../reduce/data" && pwd)
deep=$tmp
for k in 1 2 3 4 5 6; do deep=$deep/$(head -c 200 /dev/zero | tr '\0' 'd'); done
mkdir -p "$deep" && cp "$data/beam_free.inp" "$deep/m.inp"
status 0 "$FX" assemble -q "$deep/m.inp" --mtx "$tmp/mx"
for f in K M; do
    grep -qF "% from $deep/m.inp" "$tmp/mx/$f.mtx" || fail "$f.mtx does not name the model whole"
done
# export names the body whole in each matrix's comment (note[512] cut it)
status 0 "$FX" reduce -q "$deep/m.inp" -i CLAMP -i TIP -n 2 -o "$deep/b.h5"
status 0 "$FX" export -q "$deep/b.h5" --mtx "$tmp/ex"
for f in K M Ct; do
    grep -qF "% from reduced body $deep/b.h5 (see docs/body-file.md)" "$tmp/ex/$f.mtx" ||
        fail "export's $f.mtx does not name the body whole"
done
# --section of any length: a 600-digit E (the spec was cut at 511 bytes,
# losing nu=); the bar's mass rho A L = 0.785 kg
printf '*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n*ELEMENT, TYPE=T3D2, ELSET=BAR\n1, 1, 2\n' > "$tmp/bar.inp"
E=$(printf '%0600d' 0)210e9
status 0 "$FX" assemble --json "$tmp/bar.inp" --section "BAR:truss:E=$E,nu=0.3,rho=7850,A=1e-4"
/usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1]))['mass']; \
assert abs(m[0] - 0.785) < 1e-12, m" "$tmp/out" || fail "a 600-character --section"
# any number of gauges and references in a pipeline (8 gauges and 16
# frequencies or channels were the most, refused beyond): 10 gauges reach
# the reduce stage's command, 17 frequencies and 17 channels are read
{
    printf 'title: many gauges\nmodel: {mesh: %s/beam_free.inp}\n' "$data"
    printf 'reduce:\n  interface: [CLAMP, TIP]\n  modes: 2\n  gauges:\n'
    for k in $(seq 10); do printf '    - {name: g%d, at: [0.0%d, 0]}\n' "$k" "$((k - 1))"; done
    printf 'compare: {}\nsimulate: {study: st.yaml}\nchecks:\n  frequencies:\n'
    for k in $(seq 17); do printf '    - {mode: %d, hz: %d.5, what: "f%d"}\n' "$k" "$k" "$k"; done
    printf '  channels:\n'
    for k in $(seq 17); do printf '    - {name: c%d, rms: 1.5, what: "r%d"}\n' "$k" "$k"; done
} > "$tmp/g.yaml"
status 0 "$FX" run --emit ninja "$tmp/g.yaml" -o "$tmp/g"
n=$(grep -- '^ *cmd = .* reduce ' "$tmp/g/build.ninja" | grep -o -- '--gauge-at' | wc -l)
[ "$n" = 10 ] || fail "build.ninja gives reduce $n gauges, want 10"
grep -qF -- '--gauge-at 0.089999999999999997,0,0' "$tmp/g/build.ninja" ||
    fail "the tenth gauge is not in build.ninja"
# a section and its material keep their names whole (fe_material and
# fe_section held 63 characters, --section cut the group at 60): a
# 75-character element set with a negative area is named whole
set=$(head -c 75 /dev/zero | tr '\0' 'S')
sed "s/ELSET=BAR/ELSET=$set/" "$tmp/bar.inp" > "$tmp/bar2.inp"
status 1 "$FX" assemble "$tmp/bar2.inp" --section "$set:truss:E=210e9,nu=0.3,rho=7850,A=-1"
grep -qF "section '$set': area -1 must be positive" "$tmp/err" ||
    { fail "the section's name is not whole:"; cat "$tmp/err"; }
# the warning about what a deck's reader ignored names each item whole with
# its file, a 2400-character include path (a 2048-byte buffer cut it and,
# with a second item, wrote past its end)
inc=$tmp
for k in $(seq 12); do inc=$inc/$(head -c 200 /dev/zero | tr '\0' 'i'); done
mkdir -p "$inc" && printf '*NODE PRINT, NSET=X\n*EL PRINT\n' > "$inc/inc.inp"
{ cat "$tmp/bar.inp"; printf '*MATERIAL, NAME=S\n*ELASTIC\n210e9, 0.3\n*DENSITY\n7850\n'
  printf '*SOLID SECTION, ELSET=BAR, MATERIAL=S\n1e-4\n*INCLUDE, INPUT=%s/inc.inp\n' "$inc"
} > "$tmp/inc.inp"
status 0 "$FX" assemble "$tmp/inc.inp"
grep -qF "ignored (not supported): *NODE PRINT ($inc/inc.inp:1), *EL PRINT ($inc/inc.inp:2)" \
    "$tmp/err" || fail "the ignored keywords' warning is not whole"
# a gmsh physical name of any length is an element set of that name (the
# reader refused names over 79 characters, as the model did set names)
phys=$(head -c 200 /dev/zero | tr '\0' 'p')
sed "s/\"plate\"/\"$phys\"/" "$(dirname "$0")/../formats/data/quad_msh22.msh" > "$tmp/q.msh"
status 0 "$FX" assemble -q "$tmp/q.msh" --dim 3 --section "$phys:shell:E=70e9,nu=0.3,rho=2700,t=0.01"
# a study may plot any number of channels: the run report's history plot
# and its simulation line kept the first 8 (study_plot's want[8])
mkdir -p "$tmp/h"
cat > "$tmp/h/s.yaml" <<YAML
title: ten plot channels
gravity: [0, -9.81]
ground:
  points: {O: [0, 0]}
bodies:
  - {name: rod, type: rigid, mass: 1, com: [0.5, 0], inertia: 0.1, position: [0, 0],
     angle: 1, points: {O: [0, 0], P: [1, 0], Q: [0.5, 0], R: [0.25, 0], S: [0.75, 0]}}
joints:
  - {name: pin, type: revolute, points: [ground.O, rod.O], angle: 1}
analysis: {type: transient, t_end: 0.02, step: 1.0e-3}
outputs:
  channels: [angle pin, position rod.P, position rod.Q, position rod.R, position rod.S]
  plot: [pin.angle, rod.P.x, rod.P.y, rod.Q.x, rod.Q.y, rod.R.x, rod.R.y, rod.S.x, rod.S.y]
YAML
printf 'title: ten plot channels\nmodel: {mesh: %s/beam_free.inp}\n' "$data" > "$tmp/h/p.yaml"
printf 'reduce: {interface: [CLAMP, TIP], modes: 2}\nsimulate: {study: s.yaml}\n' >> "$tmp/h/p.yaml"
status 0 "$FX" run -q "$tmp/h/p.yaml" -o "$tmp/h/out"
for c in rod.R.y rod.S.x rod.S.y; do
    grep -qF "$c" "$tmp/h/out/history.svg" || fail "history.svg lacks the plotted channel $c"
    grep -qF "$c peak" "$tmp/h/out/report.md" || fail "report.md's simulation line lacks $c"
done
finish long_names
