// The porcelain vase of prm/vase.prm: a wall of 5 mm revolved about z,
// 20 cm high, 12.4 cm across. Included by vase.geo and vase_coarse.geo,
// which set the element size `size` (m) and the mesher.
SetFactory("OpenCASCADE");
t = 0.005;
// Outer profile (r, z), from the foot to the lip.
Point(1) = {0, 0, 0};
Point(2) = {0.035, 0, 0};
Point(3) = {0.055, 0.04, 0};
Point(4) = {0.062, 0.085, 0};
Point(5) = {0.042, 0.145, 0};
Point(6) = {0.030, 0.180, 0};
Point(7) = {0.040, 0.200, 0};
// Inner profile, from the lip down.
Point(8) = {0.035, 0.200, 0};
Point(9) = {0.025, 0.180, 0};
Point(10) = {0.037, 0.145, 0};
Point(11) = {0.057, 0.085, 0};
Point(12) = {0.050, 0.040, 0};
Point(13) = {0.031, t, 0};
Point(14) = {0, t, 0};
Line(1) = {1, 2};
BSpline(2) = {2, 3, 4, 5, 6, 7};
Line(3) = {7, 8};
BSpline(4) = {8, 9, 10, 11, 12, 13};
Line(5) = {13, 14};
Line(6) = {14, 1};
Curve Loop(1) = {1, 2, 3, 4, 5, 6};
Plane Surface(1) = {1};
// The profile lies in the x-y plane with y up: revolve about y.
Extrude {{0, 1, 0}, {0, 0, 0}, 2 * Pi} { Surface{1}; }
Rotate {{1, 0, 0}, {0, 0, 0}, Pi / 2} { Volume{1}; }
Mesh.CharacteristicLengthMax = size;
Mesh.CharacteristicLengthMin = 0.6 * size;
