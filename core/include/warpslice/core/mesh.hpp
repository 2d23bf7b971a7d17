#pragma once
// A validated volume mesh in its rest configuration (linear tets, 10-node tets, hexahedra, wedges
// or pyramids, or a conforming mix of the linear types), with the adjacency the slicer walks.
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

  /// A mesh whose element e has type types[e] and its nodes_per_element(types[e]) node ids next in
  /// `connectivity` (VTK order), as Gmsh, Netgen and boundary-layer meshers write them: linear
  /// tets, hexahedra, wedges and pyramids in any mix. Besides the checks above, the mix must
  /// conform: a quadrilateral face meets a quadrilateral (a pyramid's base joins a hexahedron to
  /// tets), never two triangles over the same corners; 10-node tets mix with nothing (their faces
  /// carry mid-edge nodes the linear types lack). Types all the same make a one-type mesh.
  Mesh(std::vector<Vec3> rest_nodes, std::vector<ElementType> types, std::vector<std::int32_t> connectivity,
       const std::string& source = "mesh");

  /// Builds from a file's grid: linear tets (VTK type 10), quadratic tets (24), hexahedra (12),
  /// wedges (13) or pyramids (14), of one type or a conforming mix of the linear ones. Cell data
  /// "material_id", if present, becomes labels.
  static Mesh from_grid(const UnstructuredGrid& grid, const std::string& source);

  /// Whether the elements are of more than one type.
  bool is_mixed() const { return !m_types.empty(); }
  /// The type of every element of a one-type mesh. Throws std::logic_error on a mixed mesh, whose
  /// callers ask element_type(e).
  ElementType element_type() const;
  ElementType element_type(std::size_t e) const { return m_types.empty() ? m_type : m_types[e]; }
  /// The types the mesh holds, in ElementType order.
  std::span<const ElementType> types_present() const { return m_types_present; }
  /// Elements of type `type`.
  std::size_t num_elements_of(ElementType type) const { return m_count_of_type[static_cast<std::size_t>(type)]; }
  // The slicer asks these of every element it walks: a one-type mesh answers from its type's
  // counts, kept at construction.
  int nodes_per_element(std::size_t e) const {
    return m_types.empty() ? m_uniform.nodes : static_cast<int>(m_node_offsets[e + 1] - m_node_offsets[e]);
  }
  int faces_per_element(std::size_t e) const {
    return m_types.empty() ? m_uniform.faces : static_cast<int>(m_face_offsets[e + 1] - m_face_offsets[e]);
  }
  int corners_per_element(std::size_t e) const {
    return m_types.empty() ? m_uniform.corners : warpslice::corners_per_element(m_types[e]);
  }
  /// Every node of element e, in VTK order.
  std::span<const std::int32_t> element_nodes(std::size_t e) const {
    if (m_types.empty()) {
      const auto n = static_cast<std::size_t>(m_uniform.nodes);
      return {m_connectivity.data() + n * e, n};
    }
    return {m_connectivity.data() + m_node_offsets[e], m_node_offsets[e + 1] - m_node_offsets[e]};
  }
  std::span<const std::int32_t> connectivity() const { return m_connectivity; }
  /// The elements' corner tets: the elements of a linear-tet mesh, the corners of 10-node tets
  /// (which the slicer cuts by them); empty for the other types and mixed meshes.
  std::span<const Tet> tets() const { return m_tets; }
  std::span<const Vec3> rest_nodes() const { return m_rest_nodes; }
  std::size_t num_nodes() const { return m_rest_nodes.size(); }
  std::size_t num_elements() const { return m_num_elements; }

  /// Element across local face f of element e, or -1 on the boundary.
  std::int32_t face_neighbor(std::int32_t e, int f) const { return m_face_neighbors[first_face(std::size_t(e)) + f]; }
  std::span<const BoundaryFace> boundary_faces() const { return m_boundary_faces; }
  /// Corner node ids of local face f of element e (3 for a triangle, 4 for a quadrilateral; -1 after).
  std::array<std::int32_t, 4> face_corners(std::int32_t e, int f) const;
  /// Local face f of element e as it appears in face_neighbor's table: first_face(e) + f.
  std::size_t first_face(std::size_t e) const {
    return m_types.empty() ? static_cast<std::size_t>(m_uniform.faces) * e : m_face_offsets[e];
  }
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
  void build(const std::string& source);
  void check_conformity(const std::string& source) const;

  std::vector<Vec3> m_rest_nodes;
  ElementType m_type = ElementType::Tet4;  // of every element, unless m_types is not empty
  std::vector<ElementType> m_types;        // per element, for a mixed mesh only
  struct Counts {
    int nodes = 4, faces = 4, corners = 4;
  } m_uniform;                              // of m_type's elements
  std::vector<std::size_t> m_node_offsets;  // mixed: element e's nodes start at m_connectivity[m_node_offsets[e]]
  std::vector<std::size_t> m_face_offsets;  // mixed: element e's faces start at m_face_neighbors[m_face_offsets[e]]
  std::vector<ElementType> m_types_present;
  std::array<std::size_t, static_cast<std::size_t>(ElementType::Count)> m_count_of_type{};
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

/// "hexahedra" for a one-type mesh, "mixed elements (1200 hexahedra, 80 pyramids, 160 linear tets)"
/// for a mixed one.
std::string describe_elements(const Mesh& mesh);

/// The mesh as a file holds it: its cells (VTK types 10, 24, 12, 13, 14) and, when the mesh has labels,
/// cell data "material_id". Add point data (e.g. "displacement") before writing.
UnstructuredGrid to_unstructured_grid(const Mesh& mesh);

/// Deformed node positions x = X0 + u from a displacement array (3 components per node).
/// Throws InputError naming `source` on a size mismatch or a non-finite value.
std::vector<Vec3> deformed_nodes(const Mesh& mesh, const DataArray& displacement, const std::string& source);

}  // namespace warpslice
