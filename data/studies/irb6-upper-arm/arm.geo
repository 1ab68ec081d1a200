// ASEA IRb6 upper arm (seed 002, sections 5.3.1 and 6.1) as a thin-walled
// aluminium box: 600 mm long, 100 x 140 mm outside, 5 mm wall.  The shells
// sit on the mid-surface (95 x 135 mm), so the section has the exact wall
// area 0.1*0.14 - 0.09*0.13 = 2.3e-3 m^2.  The ends are open (a tube).
// Two joint bearing bores of radius R pass through both side walls (z =
// +-W/2) at x = A and x = L - A; their edges are the bearing rings, node
// sets RING_A and RING_B, which --joint ties to joint centre nodes (RBE2 or
// RBE3, seed 002's multi-point constraint).  Mesh: 8-node quadrilaterals
// (recombined, second order, serendipity).  Mesh size: gmsh -setnumber h H.
SetFactory("OpenCASCADE");
L = 0.6;  W = 0.095;  H = 0.135;      // length (x), mid-surface width (z), height (y)
A = 0.05; R = 0.02;                    // joint centres from the ends, bore radius
DefineConstant[ h = {0.02, Name "mesh size"} ];

// side walls with the bores
Rectangle(1) = {0, -H/2, -W/2, L, H};
Rectangle(2) = {0, -H/2,  W/2, L, H};
Disk(11) = {A, 0, -W/2, R};  Disk(12) = {L - A, 0, -W/2, R};
Disk(13) = {A, 0,  W/2, R};  Disk(14) = {L - A, 0,  W/2, R};
BooleanDifference(21) = { Surface{1}; Delete; }{ Surface{11, 12}; Delete; };
BooleanDifference(22) = { Surface{2}; Delete; }{ Surface{13, 14}; Delete; };
// top and bottom walls: an x-y rectangle turned into the x-z plane
Rectangle(3) = {0, -W/2, 0, L, W};
Rotate {{1, 0, 0}, {0, 0, 0}, Pi/2} { Surface{3}; }
Translate {0, H/2, 0} { Surface{3}; }
Rectangle(4) = {0, -W/2, 0, L, W};
Rotate {{1, 0, 0}, {0, 0, 0}, Pi/2} { Surface{4}; }
Translate {0, -H/2, 0} { Surface{4}; }
// one conforming surface mesh: the walls share their corner edges
BooleanFragments{ Surface{:}; Delete; }{}

e = 1e-6;
Physical Surface("ARM") = Surface{:};
Physical Curve("RING_A") = Curve In BoundingBox{A - R - e, -R - e, -W, A + R + e, R + e, W};
Physical Curve("RING_B") = Curve In BoundingBox{L - A - R - e, -R - e, -W, L - A + R + e, R + e, W};

Mesh.CharacteristicLengthMax = h;
Mesh.RecombineAll = 1;
Mesh.Algorithm = 6;               // Frontal-Delaunay (8 crashes gmsh 4.8.4 here)
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;   // 8-node quadrilaterals, not 9-node
