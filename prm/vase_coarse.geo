// The vase of prm/vase_coarse.prm: the shape of prm/vase.prm at twice the
// element size, about 12.7K tetrahedra and 4.3K nodes. gmsh's default
// Delaunay mesher, which is deterministic: meshed at start-up, the same
// mesh on every run (smallest altitude 1.0 mm, median 4.1 mm).
size = 0.006;
Include "vase_shape.geo";
