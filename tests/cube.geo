// A 10 cm cube meshed by gmsh into unstructured tetrahedra (tests/geo_mesh.prm).
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 0.1, 0.1, 0.1};
Mesh.CharacteristicLengthMax = 0.03;
