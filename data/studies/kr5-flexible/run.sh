#!/bin/sh
# The KR5 point-to-point study (kr5.yaml, kr5-rigid.yaml): makes the flexible
# bicep and forearm by the pipeline pipeline.yaml (flexcms link: gmsh tet10
# of the links' STL, cast aluminium scaled to the URDF masses; reduce: 10
# fixed-interface modes; each link alone flexible in kr5-one.yaml), runs the
# robot with both flexible and the rigid one and the locked-arm frequencies
# of the flexible one (flexcms linearize: every joint prescribed, so locked),
# all in OUTDIR.
# Needs Debian's dart-doc (the URDF and STL) and gmsh.
# Usage: sh run.sh OUTDIR [MESH_SIZE]   (default 0.03 m; flexcms on PATH)
set -e
here=$(cd "$(dirname "$0")" && pwd)
out=${1:?usage: run.sh OUTDIR [MESH_SIZE]}
size=${2:-0.03}
mkdir -p "$out"
cp "$here/kr5.yaml" "$here/kr5-rigid.yaml" "$out/"
cd "$out"
# the pipeline: for the bicep and the forearm, flexcms link (the deck),
# reduce (10 fixed-interface modes) and kr5-one.yaml with that link
# flexible, each case's report in links/link=NAME/report.md
flexcms run "$here/pipeline.yaml" -o links --set size="$size" --json > links.json
flexcms simulate kr5.yaml -o flexible --json > flexible.json
flexcms simulate kr5-rigid.yaml -o rigid --json > rigid.json
flexcms linearize kr5.yaml --json > linearize.json
echo "kr5-flexible: results in $out (links/, flexible/, rigid/, linearize.json)" >&2
