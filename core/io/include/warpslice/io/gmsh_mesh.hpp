#pragma once
// Gmsh's mesh format (.msh): MSH 4.1 ASCII and binary, and MSH 2.2 ASCII, read into the grid the
// rest of warpslice reads (VTK cell types and node order); MSH 4.1 ASCII written from it.
//
// Read: the volume elements (4-node and 10-node tets, hexahedra, prisms, pyramids); points,
// lines and surface elements (physical groups of the boundary) are skipped. A volume element of
// another type (a 20-node hexahedron, ...) is an error naming it. Gmsh's prism points triangle
// 0-1-2 towards 3-4-5, VTK's wedge away from it: prisms come out in VTK's order (nodes 1 and 2,
// 4 and 5 swapped), as do the 10-node tet's last two mid-edge nodes. The first physical tag of
// each element's volume entity becomes cell data "material_id" (0 where an entity has none);
// without physical volumes there is none. ASCII $NodeData sections become point data, named by
// their first string tag. Node tags may be any positive numbers; points are numbered in the order
// the file lists them.
#include <filesystem>

#include "warpslice/core/unstructured_grid.hpp"

namespace warpslice {

/// Reads a .msh file; throws InputError naming the file and what is wrong.
UnstructuredGrid read_gmsh(const std::filesystem::path& path);

/// Writes MSH 4.1 ASCII (atomically): one volume entity per material_id (its physical tag), the
/// cells in Gmsh's node order, and each point-data array as a $NodeData section. Cells of types
/// Gmsh's volume elements do not cover are an error.
void write_gmsh(const std::filesystem::path& path, const UnstructuredGrid& grid);

}  // namespace warpslice
