#!/bin/sh
# Benchmark of flexcms simulate: the seed 001 four-bar (data/studies/seed001)
# with a 10-mode coupler, 1 s of simulated time at 1e-4 s steps (target:
# under 0.5 s wall), and how the cost grows with the coupler's modes and with
# the number of flexible links.  Medians over RUNS runs of the integration
# wall time the command reports (integration_wall_s) and of the process's
# user CPU time (/usr/bin/time; the better figure on a loaded machine: it
# includes reading and writing), next to the rigid-link four-bar as the
# baseline peer.
# Other jobs share the machine: every figure is printed with `uptime` and is
# provisional.
#
# Usage: bench/simulate.sh [BUILD_DIR] [RUNS]
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
runs=${2:-5}
fx=$build/tools/flexcms
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "== machine"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
echo "flexcms: $($fx --version), OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-unset}"
echo "uptime: $(uptime)"

# Bodies: the bundled coupler (Craig-Bampton, joints + 10 fixed-interface
# modes: 13 elastic coordinates with a pinned frame), and crank and rocker
# beams reduced the same way.
mkbeam() {   # mkbeam NAME LENGTH AREA INERTIA
    $py - "$tmp/$1.inp" "$2" "$3" "$4" <<'PY'
import sys
path, L, A, I = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4]
n = 20
out = ["*NODE"] + ["%d, %.6f, 0, 0" % (k + 1, L * k / n) for k in range(n + 1)]
out += ["*ELEMENT, TYPE=B21, ELSET=LINK"] + ["%d, %d, %d" % (e + 1, e + 1, e + 2) for e in range(n)]
out += ["*NSET, NSET=A", "1", "*NSET, NSET=B", "%d" % (n + 1), "*NSET, NSET=INNER", "6, 11, 16",
        "*MATERIAL, NAME=AL", "*ELASTIC", "71.0e9, 0.33", "*DENSITY", "2770.0",
        "*BEAM GENERAL SECTION, ELSET=LINK, SECTION=GENERAL, MATERIAL=AL",
        "%s, %s, 0.0, %s, 1e-11" % (A, I, I), "0.0, 0.0, -1.0"]
open(path, "w").write("\n".join(out) + "\n")
PY
    "$fx" reduce -q "$tmp/$1.inp" -i A,B -n 10 --recover all -o "$tmp/$1.h5" 2>/dev/null
}
cp "$here/data/studies/seed001/coupler.h5" "$here/data/studies/seed001/coupler.inp" "$tmp/"
mkbeam crank 0.110 108e-6 160e-12
mkbeam rocker 0.260 40e-6 9e-12

# study variants from the bundled one: 1 s, no animation, every 10th sample
base="$here/data/studies/seed001/fourbar.yaml"
variant() {   # variant OUT MODES NFLEX (NFLEX 0: all rigid)
    $py - "$base" "$1" "$2" "$3" <<'PY'
import re, sys
src, out, modes, nflex = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
y = open(src).read()
y = y.replace("t_end: 1.5", "t_end: 1.0").replace("window: [1.1107, 1.5]", "window: [0.6, 1.0]")
y = y.replace("  animation: {every: 100}\n", "").replace("every: 5", "every: 10")
y = re.sub(r"modes: 8 ", "modes: %s " % modes, y)
def flex(name, length, angle, pos):
    return ("  - name: %s\n    type: flexible\n    file: %s.h5\n    reference: pinned\n"
            "    nodes: [1, 21]\n    modes: %s\n    damping: {modal: [0.02]}\n"
            "    position: %s\n    angle: %s\n    points: {%s}\n" %
            (name, name, modes, pos, angle, "O: 1, A: 21" if name == "crank" else "O: 1, B: 21"))
blocks = re.split(r"(?m)^  - name: ", y.split("joints:")[0].split("bodies:\n")[1])
if nflex == 0:
    # rigid coupler with the coupler's mass and inertia
    y = re.sub(r"(?s)  - name: coupler\n.*?(?=  - name: rocker)",
               "  - name: coupler\n    type: rigid\n    mass: 0.031024\n    com: [0.14, 0]\n"
               "    inertia: 2.0269e-4\n    position: [0.110, 0]\n    angle: 1.173\n"
               "    points: {A: [0, 0], B: [0.280, 0]}\n", y)
    y = re.sub(r"channels: \[.*?\]", "channels: [angle A1, angle D, energy]", y, flags=re.S)
    y = y.replace("plot: [coupler.mid.strain]", "plot: [D.angle]")
if nflex >= 2:
    y = re.sub(r"(?s)  - name: rocker\n.*?(?=joints:)", flex("rocker", 0.26, 1.692, "[0.250, 0]"), y)
if nflex >= 3:
    y = re.sub(r"(?s)  - name: crank\n.*?(?=  - name: coupler)", flex("crank", 0.11, 0, "[0, 0]"), y)
open(out, "w").write(y)
PY
}

median_run() {   # median_run STUDY -> "integration_wall_s steps newton process_user_s"
    i=0
    : > "$tmp/times"
    : > "$tmp/users"
    while [ $i -lt "$runs" ]; do
        /usr/bin/time -f "%U" -o "$tmp/time" "$fx" simulate -q --json "$1" -o "$tmp/out" \
            > "$tmp/json" 2> "$tmp/err" || { cat "$tmp/err"; exit 1; }
        $py -c "import json; j=json.load(open('$tmp/json')); print(j['integration_wall_s'], j['steps'], j['newton_iterations'])" >> "$tmp/times"
        cat "$tmp/time" >> "$tmp/users"
        i=$((i + 1))
    done
    echo "$(sort -n "$tmp/times" | awk '{a[NR]=$0} END {print a[int((NR+1)/2)]}')" \
         "$(sort -n "$tmp/users" | awk '{a[NR]=$0} END {print a[int((NR+1)/2)]}')"
}

report() {   # report LABEL STUDY
    set -- "$1" "$2" $(median_run "$2" 2>/dev/null)
    if [ $# -lt 6 ]; then
        echo "  $1: FAILED: $("$fx" simulate -q "$2" -o "$tmp/out" 2>&1 | tail -1)"
        return
    fi
    printf "  %-36s %7.3f s wall %8.0f steps/s | %5.2f s user %8.0f steps/s | %4.2f Newton/step\n" \
        "$1" "$3" "$(echo "$4 / $3" | bc -l)" "$6" "$(echo "$4 / $6" | bc -l)" \
        "$(echo "$5 / $4" | bc -l)"
}

for threads in 1 2; do
    export OPENBLAS_NUM_THREADS=$threads
    echo
    echo "== OPENBLAS_NUM_THREADS=$threads; median of $runs runs of 1 s at 1e-4 s (10000 steps)"
    echo "uptime: $(uptime)"
    variant "$tmp/rigid.yaml" 1 0
    report "rigid links (peer baseline)" "$tmp/rigid.yaml"
    for m in 2 4 8 10 12; do
        variant "$tmp/m$m.yaml" $m 1
        report "flexible coupler, $m modes" "$tmp/m$m.yaml"
    done
    variant "$tmp/b2.yaml" 10 2
    report "coupler + rocker flexible, 10 modes" "$tmp/b2.yaml"
    variant "$tmp/b3.yaml" 10 3
    report "all three links flexible, 10 modes" "$tmp/b3.yaml"
done
echo
echo "uptime: $(uptime)"
