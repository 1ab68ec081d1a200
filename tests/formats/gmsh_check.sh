#!/bin/sh
# The same gmsh mesh as .inp (gmsh's own Abaqus writer) and as .msh 2.2 and
# 4.1, ASCII and binary, and as I-DEAS .unv (gmsh's writer), must give the
# same flexcms model and, where the
# element library has the type, the same K and M.
# Usage: gmsh_check.sh GMSH MODEL_COMPARE OUTDIR
GMSH=$1
case $2 in /*) CMP=$2 ;; *) CMP=$(pwd)/$2 ;; esac

out=$3
rm -rf "$out"; mkdir -p "$out"; cd "$out" || exit 1
fails=0
cat > tet.geo <<'G'
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 2, 1, 0.5};
Physical Volume("solid") = {1};
Mesh.CharacteristicLengthMax = 0.4;
G
cat > hex.geo <<'G'
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 2, 1, 0.5};
Transfinite Curve{:} = 3;
Transfinite Surface{:};
Recombine Surface{:};
Transfinite Volume{1};
Physical Volume("solid") = {1};
Mesh.SecondOrderIncomplete = 1;
G
cat > frame.geo <<'G'
Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0.5}; Point(4) = {0, 1, 1};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1}; Line(5) = {1, 3};
Physical Curve("bars") = {1, 2, 3, 4, 5};
Mesh.CharacteristicLengthMax = 0.3;
G
run() {   # run NAME GEO DIM ORDER KIND SET_IN_INP SET_IN_MSH
    name=$1; geo=$2; d=$3; order=$4; kind=$5; seti=$6; setm=$7
    "$GMSH" -"$d" -order "$order" -format msh41 "$geo" -o "$name.msh" >gmsh.log 2>&1 ||
        { echo "FAIL: gmsh $geo"; cat gmsh.log; fails=$((fails + 1)); return; }
    # gmsh's .inp writer keeps 14 digits: coordinates agree to 1e-13.
    "$GMSH" "$name.msh" -0 -format inp -o "$name.inp" >gmsh.log 2>&1
    # A .msh hexahedron is read as the incompatible-mode brick (the mesh
    # names no formulation); gmsh's .inp calls it C3D8, the trilinear one.
    sed -i 's/type=C3D8,/type=C3D8I,/' "$name.inp"
    "$CMP" "$name.inp" "$seti" "$name.msh" "$setm" "$kind" 1e-13 1e-11 ||
        fails=$((fails + 1))
    # The msh variants carry the same doubles: K and M agree to round-off.
    for f in msh22 msh41; do
        for b in "" -bin; do
            "$GMSH" "$name.msh" -0 -format $f $b -o "${name}_$f$b.msh" >gmsh.log 2>&1
            "$CMP" "$name.msh" "$setm" "${name}_$f$b.msh" "$setm" "$kind" 1e-15 1e-14 ||
                fails=$((fails + 1))
        done
    done
    "$GMSH" "$name.msh" -0 -format unv -o "$name.unv" >gmsh.log 2>&1
    "$CMP" "$name.msh" "$setm" "$name.unv" "$setm" "$kind" 1e-15 1e-14 || fails=$((fails + 1))
}
# inp sets are upper-cased; gmsh physical names are kept as written.
run tet4 tet.geo 3 1 solid SOLID solid
run tet10 tet.geo 3 2 solid SOLID solid
run hex8 hex.geo 3 1 solid SOLID solid
run hex20 hex.geo 3 2 solid SOLID solid
run frame frame.geo 1 1 truss BARS bars
echo "gmsh_check: $fails failed"
[ "$fails" -eq 0 ]
