// A 2 x 1 x 1 mm block of 2 x 2 x 2 hexahedra, by extrusion; physical volume 3.
Point(1) = {0, 0, 0, 1};
l[] = Extrude {2, 0, 0} { Point{1}; Layers{2}; };
s[] = Extrude {0, 1, 0} { Line{l[1]}; Layers{2}; Recombine; };
v[] = Extrude {0, 0, 1} { Surface{s[1]}; Layers{2}; Recombine; };
Physical Volume(3) = {v[1]};
