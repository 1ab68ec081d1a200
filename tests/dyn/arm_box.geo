// A thin-walled box link of an IRb6-like arm (seed 002 section 6.1: the upper
// arm is a 100 x 140 mm aluminium tube, 5 mm wall) with two joint bearing
// bores through both side walls (z = +-W/2) at x = A and x = L - A, whose
// edges are node sets RING_A and RING_B.  The shells sit on the mid-surface
// (W x H).  Everything can be set from the command line
// (gmsh -setnumber L 0.55 ...): the lower and upper arms of tests/dyn/
// irb6_linear_e2e.sh are two of these.  Same construction as
// data/studies/irb6-upper-arm/arm.geo, parameterised.
SetFactory("OpenCASCADE");
DefineConstant[ L = {0.6, Name "length"}, W = {0.095, Name "mid-surface width (z)"},
                H = {0.135, Name "mid-surface height (y)"}, A = {0.05, Name "joint from end"},
                R = {0.02, Name "bore radius"}, h = {0.04, Name "mesh size"} ];
Rectangle(1) = {0, -H/2, -W/2, L, H};
Rectangle(2) = {0, -H/2,  W/2, L, H};
Disk(11) = {A, 0, -W/2, R};  Disk(12) = {L - A, 0, -W/2, R};
Disk(13) = {A, 0,  W/2, R};  Disk(14) = {L - A, 0,  W/2, R};
BooleanDifference(21) = { Surface{1}; Delete; }{ Surface{11, 12}; Delete; };
BooleanDifference(22) = { Surface{2}; Delete; }{ Surface{13, 14}; Delete; };
Rectangle(3) = {0, -W/2, 0, L, W};
Rotate {{1, 0, 0}, {0, 0, 0}, Pi/2} { Surface{3}; }
Translate {0, H/2, 0} { Surface{3}; }
Rectangle(4) = {0, -W/2, 0, L, W};
Rotate {{1, 0, 0}, {0, 0, 0}, Pi/2} { Surface{4}; }
Translate {0, -H/2, 0} { Surface{4}; }
BooleanFragments{ Surface{:}; Delete; }{}
e = 1e-6;
Physical Surface("ARM") = Surface{:};
Physical Curve("RING_A") = Curve In BoundingBox{A - R - e, -R - e, -W, A + R + e, R + e, W};
Physical Curve("RING_B") = Curve In BoundingBox{L - A - R - e, -R - e, -W, L - A + R + e, R + e, W};
Mesh.CharacteristicLengthMax = h;
Mesh.RecombineAll = 1;
Mesh.Algorithm = 6;
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
