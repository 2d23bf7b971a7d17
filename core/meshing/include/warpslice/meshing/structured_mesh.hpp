#pragma once
// Meshes made rather than read: structured boxes of tets and hexahedra, and a mesh of one type
// refined or split into others (10-node tets, wedges, pyramids, a mix of every linear type).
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

/// A conforming mix of every linear type from a hexahedral mesh, as hex-dominant meshers make:
/// hexahedron e stays one where kind(e) is Hex8, becomes two wedges as in wedge_mesh (Wedge6),
/// or six pyramids around a new centre node as in pyramid_mesh (Pyr5), each pyramid whose base
/// is on the mesh boundary split into two linear tets. A wedge cell's bottom and top neighbours
/// must be wedge cells numbered alike (or the boundary), or the mesh does not conform and is
/// refused. Labels kept.
Mesh mixed_mesh(const Mesh& hexahedra, const std::function<ElementType(std::size_t)>& kind);

/// The box of structured_hex_mesh in thirds along x: hexahedra, then pyramids (tets on the
/// boundary), then wedges; the mixed mesh of `warpslice mesh --elements mixed`.
Mesh mixed_box_mesh(const std::array<int, 3>& cells, const Vec3& cell, const Vec3& origin);

}  // namespace warpslice
