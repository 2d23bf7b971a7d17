// A hybrid mesh as Gmsh makes one: a block of hexahedra (quadrilaterals extruded in layers),
// beside it a block of prisms (triangles extruded in layers), and above the hexahedra a block
// meshed with tets, which Gmsh joins to the hexahedra's quadrilateral top with pyramids.
Point(1) = {0, 0, 0, 0.5};
Point(2) = {1, 0, 0, 0.5};
Point(3) = {2, 0, 0, 0.5};
Point(4) = {2, 1, 0, 0.5};
Point(5) = {1, 1, 0, 0.5};
Point(6) = {0, 1, 0, 0.5};
Line(1) = {1, 2}; Line(2) = {2, 5}; Line(3) = {5, 6}; Line(4) = {6, 1};
Line(5) = {2, 3}; Line(6) = {3, 4}; Line(7) = {4, 5};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, -2}; Plane Surface(2) = {2};
Transfinite Curve{1, 2, 3, 4, 5, 6, 7} = 3;
Transfinite Surface{1};
Recombine Surface{1};
hex[] = Extrude {0, 0, 1} { Surface{1}; Layers{2}; Recombine; };
prism[] = Extrude {0, 0, 1} { Surface{2}; Layers{2}; Recombine; };
tet[] = Extrude {0, 0, 1} { Surface{hex[0]}; };
Physical Volume("hexahedra", 1) = {hex[1]};
Physical Volume("prisms", 2) = {prism[1]};
Physical Volume("tets and pyramids", 3) = {tet[1]};
