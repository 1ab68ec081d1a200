// Two-by-one quadrilateral plate; sources of the quad_*.msh test files:
//   gmsh -2 -format msh22|msh41 [-bin] quad.geo -o quad_...msh
Point(1) = {0, 0, 0}; Point(2) = {2, 0, 0}; Point(3) = {2, 1, 0}; Point(4) = {0, 1, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Transfinite Curve{1, 3} = 3; Transfinite Curve{2, 4} = 2;
Transfinite Surface{1}; Recombine Surface{1};
Physical Surface("plate") = {1};
Physical Surface(5) = {1};
Physical Curve("clamped edge") = {4};
Physical Point("corner") = {3};
