// Follower link of a high-speed punching four-bar (seed 004): a flat steel
// plate with holes, meshed with linear plane-stress quadrilaterals.  The
// outline is a stadium (length L between the joint centres, half-width R,
// semicircular ends); bearing bores of radius RB at the joint centres
// (0, 0) and (L, 0), node sets BORE_A and BORE_B; three lightening holes of
// radius RH in the web.  Plate area by hand:
//   2 R L + pi R^2 - 2 pi RB^2 - 3 pi RH^2.
// The seed gives no dimensions; these are ours.  Mesh size: -setnumber h H.
SetFactory("OpenCASCADE");
L = 0.2;  R = 0.03;  RB = 0.012;  RH = 0.01;
DefineConstant[ h = {0.004, Name "mesh size"} ];

Rectangle(1) = {0, -R, 0, L, 2*R};
Disk(2) = {0, 0, 0, R};
Disk(3) = {L, 0, 0, R};
BooleanUnion(4) = { Surface{1}; Delete; }{ Surface{2, 3}; Delete; };
Disk(5) = {0, 0, 0, RB};
Disk(6) = {L, 0, 0, RB};
Disk(7) = {0.3*L, 0, 0, RH};
Disk(8) = {0.5*L, 0, 0, RH};
Disk(9) = {0.7*L, 0, 0, RH};
BooleanDifference(10) = { Surface{4}; Delete; }{ Surface{5:9}; Delete; };

e = 1e-6;
Physical Surface("PLATE") = Surface{:};
Physical Curve("BORE_A") = Curve In BoundingBox{-RB - e, -RB - e, -e, RB + e, RB + e, e};
Physical Curve("BORE_B") = Curve In BoundingBox{L - RB - e, -RB - e, -e, L + RB + e, RB + e, e};

Mesh.CharacteristicLengthMax = h;
Mesh.RecombineAll = 1;
Mesh.Algorithm = 6;
Mesh.ElementOrder = 1;
