// The same block as triangles extruded into prisms (Gmsh's order: triangle 0-1-2 faces 3-4-5).
Point(1) = {0, 0, 0, 1};
l[] = Extrude {2, 0, 0} { Point{1}; Layers{2}; };
s[] = Extrude {0, 1, 0} { Line{l[1]}; Layers{2}; };
v[] = Extrude {0, 0, 1} { Surface{s[1]}; Layers{2}; Recombine; };
Physical Volume(5) = {v[1]};
