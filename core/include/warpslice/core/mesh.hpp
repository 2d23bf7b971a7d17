#pragma once
// A validated tetrahedral mesh in its rest configuration, with the adjacency the slicer walks.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "warpslice/core/types.hpp"
#include "warpslice/core/unstructured_grid.hpp"

namespace warpslice {

/// A face of the mesh boundary: local face `face` (Tet4::kFaces) of element `element`.
struct BoundaryFace {
  std::int32_t element;
  std::int32_t face;
};

class Mesh {
 public:
  using Tet = std::array<std::int32_t, 4>;

  /// Validates and builds adjacency. Throws InputError naming `source` for: no nodes or elements,
  /// non-finite coordinates, node index out of range, a node repeated in one element, a
  /// zero-volume element, or a face shared by more than two elements. Negatively oriented tets are
  /// reoriented (corners 1 and 2 swapped) and counted in num_reoriented().
  Mesh(std::vector<Vec3> rest_nodes, std::vector<Tet> tets, const std::string& source = "mesh");

  /// Builds from a file's grid: every cell must be a linear tet (VTK type 10); quadratic tets
  /// (type 24) are sliced by their corner nodes. Cell data "material_id", if present, becomes labels.
  static Mesh from_grid(const UnstructuredGrid& grid, const std::string& source);

  std::span<const Vec3> rest_nodes() const { return m_rest_nodes; }
  std::span<const Tet> tets() const { return m_tets; }
  std::size_t num_nodes() const { return m_rest_nodes.size(); }
  std::size_t num_elements() const { return m_tets.size(); }

  /// Element across local face f of element e, or -1 on the boundary.
  std::int32_t face_neighbor(std::int32_t e, int f) const { return m_face_neighbors[4 * std::size_t(e) + f]; }
  std::span<const BoundaryFace> boundary_faces() const { return m_boundary_faces; }
  /// Nodes that lie on the boundary, ascending.
  std::span<const std::int32_t> boundary_nodes() const { return m_boundary_nodes; }
  /// Unique edges as (lower id, higher id), sorted.
  std::span<const std::array<std::int32_t, 2>> edges() const { return m_edges; }
  /// Per-element label (material id); empty when the file had none.
  std::span<const std::int32_t> labels() const { return m_labels; }
  void set_labels(std::vector<std::int32_t> labels, const std::string& source);
  std::size_t num_reoriented() const { return m_num_reoriented; }
  /// Smallest and largest corner of the rest nodes' bounding box.
  std::pair<Vec3, Vec3> rest_bounds() const;

 private:
  std::vector<Vec3> m_rest_nodes;
  std::vector<Tet> m_tets;
  std::vector<std::int32_t> m_face_neighbors;
  std::vector<BoundaryFace> m_boundary_faces;
  std::vector<std::int32_t> m_boundary_nodes;
  std::vector<std::array<std::int32_t, 2>> m_edges;
  std::vector<std::int32_t> m_labels;
  std::size_t m_num_reoriented = 0;
};

/// The mesh as a file holds it: linear tets (VTK type 10) and, when the mesh has labels, cell
/// data "material_id". Add point data (e.g. "displacement") before writing.
UnstructuredGrid to_unstructured_grid(const Mesh& mesh);

/// Kuhn triangulation of a box of nx x ny x nz cells of size `cell` from `origin`: six tets per
/// cell around its main diagonal, conforming across cells. `keep(i, j, k)` drops cells (and the
/// nodes only they use) for non-box shapes.
Mesh structured_tet_mesh(const std::array<int, 3>& cells, const Vec3& cell, const Vec3& origin,
                         const std::function<bool(int, int, int)>& keep = {});

/// Deformed node positions x = X0 + u from a displacement array (3 components per node).
/// Throws InputError naming `source` on a size mismatch or a non-finite value.
std::vector<Vec3> deformed_nodes(const Mesh& mesh, const DataArray& displacement, const std::string& source);

}  // namespace warpslice
