#!/bin/sh
# Real-time factor of the spatial arm study (data/studies/irb6-arm: the
# IRb6-like three-link arm, 14 Hz flexible joints, point-to-point motors,
# 6 kg payload, 1.5 s simulated) and its growth with the number of elastic
# modes of the flexible upper arm (the seed 002 box, Craig-Bampton with 12
# fixed-interface modes, re-diagonalised and cut to N modes in the arm).
# RTF = simulated seconds per wall second of the integration (flexcms
# simulate's integration_wall_s; reading and writing excluded), the best of
# RUNS runs.  modes 0 is arm-rigid.yaml's rigid upper arm with the same
# joints (not the same link: its mass is the seed's arm with wrist).  The
# machine is shared: the load average is printed before and after.
#
# Usage: bench/dyn-spatial.sh [BUILD_DIR] [RUNS] [STEP]
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
runs=${2:-3}
step=${3:-5.0e-4}
fx=$build/tools/flexcms
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OPENBLAS_NUM_THREADS=1
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
echo "uptime before: $(uptime)"
# the reduced upper arm (mesh h = 0.02, whose node ids the study names)
"$fx" run "$here/data/studies/irb6-arm/pipeline.yaml" -o "$work/run" -q > /dev/null
best() {   # study file -> "steps newton/step factorizations/step wall rtf"
    b=""
    i=0
    while [ "$i" -lt "$runs" ]; do
        "$fx" simulate "$1" -o "$work/out" --json -q > "$work/j.json" 2> /dev/null
        w=$(python3 -c "import json; d=json.load(open('$work/j.json')); print(d['integration_wall_s'], d['steps'], d['t_end'], d['newton_iterations'], d['factorizations'])")
        set -- "$1" $w
        if [ -z "$b" ] || python3 -c "import sys; sys.exit(0 if $2 < $b else 1)"; then b=$2; fi
        steps=$3
        tend=$4
        nit=$5
        nfa=$6
        set -- "$1"
        i=$((i + 1))
    done
    python3 -c "print('%6d %7.2f %7.2f %9.3f %8.2f' % ($steps, $nit / $steps, $nfa / $steps, $b, $tend / $b))"
}
printf "%6s %6s %7s %7s %9s %8s\n" modes steps newton fact wall_s RTF
sed "s/step: 1.0e-3/step: $step/" "$here/data/studies/irb6-arm/arm-rigid.yaml" > "$work/rigid.yaml"
printf "%6s %s\n" 0 "$(best "$work/rigid.yaml")"
# the study as the pipeline substituted it (body, node ids, modes: 8)
for n in 1 2 4 8 12; do
    sed -e "s/modes: 8,/modes: $n,/" -e "s/step: 5.0e-4/step: $step/" \
        "$work/run/simulate.yaml" > "$work/run/arm$n.yaml"
    printf "%6s %s\n" "$n" "$(best "$work/run/arm$n.yaml")"
done
echo "uptime after: $(uptime)"
