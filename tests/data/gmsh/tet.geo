// The block as tets, two physical volumes (its halves x < 1 and x > 1).
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Box(2) = {1, 0, 0, 1, 1, 1};
Coherence;
Physical Volume(11) = {1};
Physical Volume(12) = {2};
Mesh.MeshSizeFactor = 3;
