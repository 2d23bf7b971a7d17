#pragma once
// A validated volume mesh in its rest configuration (linear tets, 10-node tets, hexahedra, wedges
// or pyramids, one type per mesh), with the adjacency the slicer walks.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "warpslice/core/types.hpp"
#include "warpslice/core/unstructured_grid.hpp"
#include "warpslice/elements/element_type.hpp"

namespace warpslice {

/// A face of the mesh boundary: local face `face` (the element type's kFaces) of element `element`.
struct BoundaryFace {
  std::int32_t element;
  std::int32_t face;
};

// The element types a mesh can hold are elements/element_registry.hpp's; these read its traits.
int nodes_per_element(ElementType type);
int corners_per_element(ElementType type);
int faces_per_element(ElementType type);
int vtk_cell_type(ElementType type);
const char* element_type_name(ElementType type);    ///< "linear tet", "10-node tet", "hexahedron", ...
const char* element_type_plural(ElementType type);  ///< "linear tets", "10-node tets", "hexahedra", ...

class Mesh {
 public:
  using Tet = std::array<std::int32_t, 4>;

  /// A linear-tet mesh. Validates and builds adjacency. Throws InputError naming `source` for: no
  /// nodes or elements, non-finite coordinates, node index out of range, a node repeated in one
  /// element, a zero-volume element, or a face shared by more than two elements. Negatively
  /// oriented tets are reoriented (corners 1 and 2 swapped) and counted in num_reoriented().
  Mesh(std::vector<Vec3> rest_nodes, std::vector<Tet> tets, const std::string& source = "mesh");

  /// A mesh of any one element type: `connectivity` holds nodes_per_element(type) node ids per
  /// element in VTK order. Besides the checks above: a 10-node tet whose curved map folds, and a
  /// hexahedron, wedge or pyramid whose map is not one-to-one (its Jacobian not positive
  /// everywhere: inverted, twisted, flat or folded inside) are errors; elements given mirrored
  /// (every Jacobian checked negative, e.g. a wedge in Gmsh's order) are reoriented.
  Mesh(std::vector<Vec3> rest_nodes, ElementType type, std::vector<std::int32_t> connectivity,
       const std::string& source = "mesh");

  /// Builds from a file's grid: linear tets (VTK type 10), quadratic tets (24), hexahedra (12),
  /// wedges (13) or pyramids (14), one type per file; mixed files are refused. Cell data
  /// "material_id", if present, becomes labels.
  static Mesh from_grid(const UnstructuredGrid& grid, const std::string& source);

  ElementType element_type() const { return m_type; }
  int nodes_per_element() const { return warpslice::nodes_per_element(m_type); }
  int faces_per_element() const { return warpslice::faces_per_element(m_type); }
  /// Every node of element e, in VTK order.
  std::span<const std::int32_t> element_nodes(std::size_t e) const {
    const auto n = static_cast<std::size_t>(nodes_per_element());
    return {m_connectivity.data() + n * e, n};
  }
  std::span<const std::int32_t> connectivity() const { return m_connectivity; }
  /// The elements' corner tets: the elements of a linear-tet mesh, the corners of 10-node tets
  /// (which the slicer cuts by them); empty for hexahedra.
  std::span<const Tet> tets() const { return m_tets; }
  std::span<const Vec3> rest_nodes() const { return m_rest_nodes; }
  std::size_t num_nodes() const { return m_rest_nodes.size(); }
  std::size_t num_elements() const { return m_num_elements; }

  /// Element across local face f of element e, or -1 on the boundary.
  std::int32_t face_neighbor(std::int32_t e, int f) const {
    return m_face_neighbors[static_cast<std::size_t>(faces_per_element()) * std::size_t(e) + f];
  }
  std::span<const BoundaryFace> boundary_faces() const { return m_boundary_faces; }
  /// Corner node ids of local face f of element e (3 for a triangle, 4 for a quadrilateral; -1 after).
  std::array<std::int32_t, 4> face_corners(std::int32_t e, int f) const;
  /// Nodes that lie on the boundary (every node of a boundary face), ascending.
  std::span<const std::int32_t> boundary_nodes() const { return m_boundary_nodes; }
  /// Unique corner-to-corner edges as (lower id, higher id), sorted.
  std::span<const std::array<std::int32_t, 2>> edges() const { return m_edges; }
  /// Per-element label (material id); empty when the file had none.
  std::span<const std::int32_t> labels() const { return m_labels; }
  void set_labels(std::vector<std::int32_t> labels, const std::string& source);
  std::size_t num_reoriented() const { return m_num_reoriented; }
  /// Smallest and largest corner of the rest nodes' bounding box.
  std::pair<Vec3, Vec3> rest_bounds() const;

 private:
  template <class Element>
  void build(const std::string& source);

  std::vector<Vec3> m_rest_nodes;
  ElementType m_type = ElementType::Tet4;
  std::vector<std::int32_t> m_connectivity;
  std::size_t m_num_elements = 0;
  std::vector<Tet> m_tets;
  std::vector<std::int32_t> m_face_neighbors;
  std::vector<BoundaryFace> m_boundary_faces;
  std::vector<std::int32_t> m_boundary_nodes;
  std::vector<std::array<std::int32_t, 2>> m_edges;
  std::vector<std::int32_t> m_labels;
  std::size_t m_num_reoriented = 0;
};

/// The mesh as a file holds it: its cells (VTK type 10, 24 or 12) and, when the mesh has labels,
/// cell data "material_id". Add point data (e.g. "displacement") before writing.
UnstructuredGrid to_unstructured_grid(const Mesh& mesh);

/// Deformed node positions x = X0 + u from a displacement array (3 components per node).
/// Throws InputError naming `source` on a size mismatch or a non-finite value.
std::vector<Vec3> deformed_nodes(const Mesh& mesh, const DataArray& displacement, const std::string& source);

}  // namespace warpslice
