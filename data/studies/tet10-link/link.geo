// A solid link as CAD links are meshed: quadratic tetrahedra (tet10).  A
// steel bar L x B x T (x, y, z) with two through bores of radius RB along z
// at x = A and x = L - A, their surfaces node sets BORE_A and BORE_B (tie
// them to joint centre nodes with --joint).  Volume by hand:
//   L B T - 2 pi RB^2 T.
// Mesh size: gmsh -setnumber h H.
SetFactory("OpenCASCADE");
L = 0.3;  B = 0.04;  T = 0.02;  A = 0.03;  RB = 0.01;
DefineConstant[ h = {0.008, Name "mesh size"} ];

Box(1) = {0, -B/2, 0, L, B, T};
Cylinder(2) = {A, 0, -T, 0, 0, 3*T, RB};
Cylinder(3) = {L - A, 0, -T, 0, 0, 3*T, RB};
BooleanDifference(4) = { Volume{1}; Delete; }{ Volume{2, 3}; Delete; };

e = 1e-6;
Physical Volume("LINK") = Volume{:};
Physical Surface("BORE_A") = Surface In BoundingBox{A - RB - e, -RB - e, -e, A + RB + e, RB + e, T + e};
Physical Surface("BORE_B") = Surface In BoundingBox{L - A - RB - e, -RB - e, -e, L - A + RB + e, RB + e, T + e};

Mesh.CharacteristicLengthMax = h;
Mesh.ElementOrder = 2;
Mesh.HighOrderOptimize = 2;     // untangle curved tets at the bores (jac > 0)
