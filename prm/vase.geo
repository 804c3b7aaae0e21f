// The vase of prm/vase.prm, about 40K tetrahedra (the paper's 40.4K).
// prm/vase.msh was made from this file with
//   gmsh -3 -format msh2 prm/vase.geo -o prm/vase.msh
// (gmsh 4.8.4, Debian 12). HXT with its optimiser: gmsh's default Delaunay
// mesher leaves slivers (smallest altitude 0.35 mm against a median of
// 2.6 mm) that cut the explicit step 3x; HXT's smallest is 1.2 mm. HXT is
// not deterministic, so the mesh is shipped: every run and every machine
// uses the same one.
size = 0.00335;
Include "vase_shape.geo";
Mesh.Algorithm3D = 10;
Mesh.Optimize = 1;
Mesh.OptimizeThreshold = 0.5;
