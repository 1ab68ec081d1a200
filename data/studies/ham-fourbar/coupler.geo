// Seed 000 (Ham 1991): the coupler of the steel four-bar, a 2 m bar of
// cross-section A = 1e-4 m^2, as 10 planar beam elements along x.  Node 1 is
// joint A (physical point A), node 2 joint B (physical point B).  The
// section (a round rod of that area) comes from the pipeline.
L = 2.0;
Point(1) = {0, 0, 0};
Point(2) = {L, 0, 0};
Line(1) = {1, 2};
Transfinite Curve{1} = 11;
Physical Curve("COUPLER") = {1};
Physical Point("A") = {1};
Physical Point("B") = {2};
