#pragma once
// Meshes made rather than read: structured boxes of tets and hexahedra, and a mesh of one type
// refined or split into another (10-node tets, wedges, pyramids).
#include <array>
#include <functional>

#include "warpslice/core/mesh.hpp"

namespace warpslice {

/// Kuhn triangulation of a box of nx x ny x nz cells of size `cell` from `origin`: six tets per
/// cell around its main diagonal, conforming across cells. `keep(i, j, k)` drops cells (and the
/// nodes only they use) for non-box shapes.
Mesh structured_tet_mesh(const std::array<int, 3>& cells, const Vec3& cell, const Vec3& origin,
                         const std::function<bool(int, int, int)>& keep = {});

/// Hexahedral mesh of a box of nx x ny x nz cells of size `cell` from `origin`; `keep(i, j, k)`
/// drops cells (and the nodes only they use).
Mesh structured_hex_mesh(const std::array<int, 3>& cells, const Vec3& cell, const Vec3& origin,
                         const std::function<bool(int, int, int)>& keep = {});

/// The 10-node version of a linear-tet mesh: one new node at the middle of every edge (numbered
/// after the old nodes, in the order of `edges()`), labels kept.
Mesh quadratic_tet_mesh(const Mesh& linear);

/// Each hexahedron of `hexahedra` as two wedges (VTK order), its bottom and top faces cut along
/// the diagonals from corners 0 and 4; labels kept. Conforming where the hexahedra conform and
/// are numbered alike (structured_hex_mesh).
Mesh wedge_mesh(const Mesh& hexahedra);

/// Each hexahedron of `hexahedra` as six pyramids, one on each face, with their apex at a new
/// node in the cell's centre (numbered after the old nodes, in element order); labels kept.
Mesh pyramid_mesh(const Mesh& hexahedra);

}  // namespace warpslice
