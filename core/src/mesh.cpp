#include "warpslice/core/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <optional>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/element_registry.hpp"
#include "warpslice/elements/jacobian_positivity.hpp"

namespace warpslice {
namespace {

// Below this |det| / L^3 (L the longest edge) an element counts as flat: no map back to rest exists.
constexpr double kFlatTolerance = 1e-14;

template <class Element>
ElementNodes<Element> nodes_of(const std::vector<Vec3>& x, const std::int32_t* t) {
  ElementNodes<Element> nodes;
  for (int k = 0; k < Element::kNumNodes; ++k) nodes[k] = x[t[k]];
  return nodes;
}

template <class Element>
double longest_edge(const ElementNodes<Element>& x) {
  double longest = 0.0;
  for (const auto& edge : Element::kEdges) longest = std::max(longest, (x[edge[0]] - x[edge[1]]).norm());
  return longest;
}

// Jacobian determinants where the map is checked: the corners (but a pyramid's apex, where it
// vanishes by construction), and for curved elements the quadrature points too.
template <class Element>
std::vector<double> jacobian_signs(const ElementNodes<Element>& x) {
  std::vector<double> dets;
  for (int k = 0; k < Element::kNumCorners; ++k) {
    if constexpr (requires { Element::kApex; })
      if (k == Element::kApex) continue;
    const auto& c = Element::kCorners[static_cast<std::size_t>(k)];
    dets.push_back(map_jacobian<Element>(x, Vec3(c[0], c[1], c[2])).determinant());
  }
  for (const QuadraturePoint& q : Element::quadrature()) dets.push_back(map_jacobian<Element>(x, q.xi).determinant());
  return dets;
}

// Puts element t in positive orientation (returns true if it had to be mirrored) or throws.
template <class Element>
bool orient(const std::vector<Vec3>& x, std::int32_t* t, std::size_t e, const std::string& source) {
  auto describe = [&] {
    std::string ids;
    for (int k = 0; k < Element::kNumNodes; ++k) ids += fmt::format("{}{}", k ? " " : "", t[k]);
    return ids;
  };
  // Jacobian signs at the checked points: (positive, negative, checked).
  auto state = [&]() {
    const auto nodes = nodes_of<Element>(x, t);
    const double scale = std::pow(longest_edge<Element>(nodes), 3) * kFlatTolerance;
    const std::vector<double> dets = jacobian_signs<Element>(nodes);
    int positive = 0, negative = 0;
    for (double d : dets) positive += d > scale, negative += d < -scale;
    return std::tuple{positive, negative, static_cast<int>(dets.size())};
  };
  auto [positive, negative, checked] = state();
  bool mirrored = false;
  if (negative == checked) {
    std::array<std::int32_t, Element::kNumNodes> mirror;
    for (int k = 0; k < Element::kNumNodes; ++k) mirror[k] = t[Element::kMirror[k]];
    std::copy(mirror.begin(), mirror.end(), t);
    mirrored = true;
    std::tie(positive, negative, checked) = state();
  }
  if constexpr (Element::kPixelMapping == PixelMapping::PerPixel) {
    // A generous budget: a rest mesh is checked once, and a cell left undecided would be refused.
    if (positive == checked && !jacobian_is_positive<Element>(nodes_of<Element>(x, t), 4096))
      throw InputError(
          fmt::format("{}: element {} ({}, nodes {}) folds inside, or comes within rounding of "
                      "it: its Jacobian is positive at its corners and quadrature points but not "
                      "everywhere in it",
                      source, e, Element::kName, describe()));
  }
  if (positive == checked) return mirrored;
  if (Element::kAffine)
    throw InputError(fmt::format("{}: element {} (nodes {}) has zero volume", source, e, describe()));
  throw InputError(
      fmt::format("{}: element {} ({}, nodes {}) is inverted, twisted or flat: its Jacobian changes sign "
                  "inside it ({} of {} checked points positive)",
                  source, e, Element::kName, describe(), positive, checked));
}

ElementType type_from_vtk(int vtk, std::size_t cell, const std::string& source) {
  // Called once per cell of a file: the message is formed only when the type is unknown.
  std::optional<ElementType> type;
  for_each_element_type([&](auto element) {
    if (decltype(element)::kVtkCellType == vtk) type = decltype(element)::kType;
  });
  if (type) return *type;
  std::string supported;
  for_each_element_type([&](auto element) {
    using Element = decltype(element);
    supported += fmt::format("{}{} ({})", supported.empty() ? "" : ", ", Element::kVtkCellType, Element::kName);
  });
  throw InputError(fmt::format("{}: cell {} has VTK type {}; supported are {}", source, cell, vtk, supported));
}

}  // namespace

int nodes_per_element(ElementType type) {
  return visit_element(type, [](auto element) { return decltype(element)::kNumNodes; });
}
int corners_per_element(ElementType type) {
  return visit_element(type, [](auto element) { return decltype(element)::kNumCorners; });
}
int faces_per_element(ElementType type) {
  return visit_element(type, [](auto element) { return decltype(element)::kNumFaces; });
}
int vtk_cell_type(ElementType type) {
  return visit_element(type, [](auto element) { return decltype(element)::kVtkCellType; });
}
const char* element_type_name(ElementType type) {
  return visit_element(type, [](auto element) { return decltype(element)::kName; });
}
const char* element_type_plural(ElementType type) {
  return visit_element(type, [](auto element) { return decltype(element)::kPlural; });
}

Mesh::Mesh(std::vector<Vec3> rest_nodes, std::vector<Tet> tets, const std::string& source)
    : m_rest_nodes(std::move(rest_nodes)), m_type(ElementType::Tet4) {
  m_connectivity.reserve(4 * tets.size());
  for (const Tet& t : tets) m_connectivity.insert(m_connectivity.end(), t.begin(), t.end());
  m_num_elements = tets.size();
  build(source);
}

Mesh::Mesh(std::vector<Vec3> rest_nodes, ElementType type, std::vector<std::int32_t> connectivity,
           const std::string& source)
    : m_rest_nodes(std::move(rest_nodes)), m_type(type), m_connectivity(std::move(connectivity)) {
  const auto n = static_cast<std::size_t>(warpslice::nodes_per_element(type));
  if (m_connectivity.size() % n != 0)
    throw InputError(fmt::format("{}: {} node ids do not make whole {} of {} nodes each", source, m_connectivity.size(),
                                 element_type_plural(type), n));
  m_num_elements = m_connectivity.size() / n;
  build(source);
}

Mesh::Mesh(std::vector<Vec3> rest_nodes, std::vector<ElementType> types, std::vector<std::int32_t> connectivity,
           const std::string& source)
    : m_rest_nodes(std::move(rest_nodes)), m_connectivity(std::move(connectivity)), m_num_elements(types.size()) {
  std::size_t expected = 0;
  for (const ElementType type : types) {
    if (static_cast<std::size_t>(type) >= static_cast<std::size_t>(ElementType::Count))
      throw InputError(fmt::format("{}: element type {} is not one of warpslice's", source, static_cast<int>(type)));
    expected += static_cast<std::size_t>(warpslice::nodes_per_element(type));
  }
  if (expected != m_connectivity.size())
    throw InputError(fmt::format("{}: the {} elements have {} nodes together, but {} node ids were given", source,
                                 types.size(), expected, m_connectivity.size()));
  if (!types.empty()) m_type = types.front();
  if (std::any_of(types.begin(), types.end(), [&](ElementType t) { return t != m_type; })) {
    const auto tet10 = std::find(types.begin(), types.end(), ElementType::Tet10);
    if (tet10 != types.end())
      throw InputError(
          fmt::format("{}: element {} is a 10-node tet in a mesh of several element types; 10-node tets mix with "
                      "no other type (their faces carry mid-edge nodes that linear elements lack)",
                      source, tet10 - types.begin()));
    m_types = std::move(types);
    m_node_offsets.reserve(m_num_elements + 1);
    m_face_offsets.reserve(m_num_elements + 1);
    m_node_offsets.push_back(0);
    m_face_offsets.push_back(0);
    for (const ElementType type : m_types) {
      m_node_offsets.push_back(m_node_offsets.back() + static_cast<std::size_t>(warpslice::nodes_per_element(type)));
      m_face_offsets.push_back(m_face_offsets.back() + static_cast<std::size_t>(warpslice::faces_per_element(type)));
    }
  }
  build(source);
}

ElementType Mesh::element_type() const {
  if (is_mixed())
    throw std::logic_error("Mesh::element_type(): the mesh holds several element types; ask element_type(e)");
  return m_type;
}

void Mesh::build(const std::string& source) {
  m_uniform = {warpslice::nodes_per_element(m_type), warpslice::faces_per_element(m_type),
               warpslice::corners_per_element(m_type)};
  if (m_rest_nodes.empty()) throw InputError(fmt::format("{}: the mesh has no nodes", source));
  if (m_num_elements == 0) throw InputError(fmt::format("{}: the mesh has no elements", source));
  const std::size_t num_faces = is_mixed() ? m_face_offsets.back() : first_face(m_num_elements);
  if (m_rest_nodes.size() > static_cast<std::size_t>(INT32_MAX) || num_faces > static_cast<std::size_t>(INT32_MAX))
    throw InputError(fmt::format("{}: too many nodes or elements", source));
  for (std::size_t n = 0; n < m_rest_nodes.size(); ++n)
    if (!m_rest_nodes[n].allFinite())
      throw InputError(fmt::format("{}: node {}'s coordinates are not all finite numbers ({}, {}, {})", source, n,
                                   m_rest_nodes[n].x(), m_rest_nodes[n].y(), m_rest_nodes[n].z()));

  const auto num_nodes = static_cast<std::int32_t>(m_rest_nodes.size());
  for (std::size_t e = 0; e < m_num_elements; ++e) {
    const std::span<const std::int32_t> nodes = element_nodes(e);
    std::int32_t* t = m_connectivity.data() + (nodes.data() - m_connectivity.data());
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      if (t[k] < 0 || t[k] >= num_nodes)
        throw InputError(fmt::format("{}: element {} refers to node {}, but node ids run from 0 to {}", source, e, t[k],
                                     num_nodes - 1));
      for (std::size_t l = 0; l < k; ++l)
        if (t[k] == t[l]) throw InputError(fmt::format("{}: element {} uses node {} twice", source, e, t[k]));
    }
    const bool mirrored = visit_element(
        element_type(e), [&](auto element) { return orient<decltype(element)>(m_rest_nodes, t, e, source); });
    if (mirrored) ++m_num_reoriented;
    ++m_count_of_type[static_cast<std::size_t>(element_type(e))];
  }
  for (std::size_t k = 0; k < m_count_of_type.size(); ++k)
    if (m_count_of_type[k] > 0) m_types_present.push_back(static_cast<ElementType>(k));

  // Faces: sort (sorted corner ids, element, local face) so that matching faces are adjacent.
  // A triangle's key ends in -1, so it never matches a quadrilateral.
  struct FaceKey {
    std::array<std::int32_t, 4> nodes;
    std::int32_t element;
    std::int32_t face;
  };
  std::vector<FaceKey> faces;
  faces.reserve(num_faces);
  for (std::size_t e = 0; e < m_num_elements; ++e)
    for (int f = 0; f < faces_per_element(e); ++f) {
      std::array<std::int32_t, 4> key = face_corners(static_cast<std::int32_t>(e), f);
      // Insertion sort of the face's corners: a triangle's padding stays last.
      const int size = key[3] < 0 ? 3 : 4;
      for (int a = 1; a < size; ++a)
        for (int b = a; b > 0 && key[b - 1] > key[b]; --b) std::swap(key[b - 1], key[b]);
      faces.push_back({key, static_cast<std::int32_t>(e), f});
    }
  std::sort(faces.begin(), faces.end(), [](const FaceKey& a, const FaceKey& b) {
    return a.nodes != b.nodes ? a.nodes < b.nodes : a.element < b.element;
  });
  m_face_neighbors.assign(num_faces, -1);
  for (std::size_t k = 0; k < faces.size();) {
    std::size_t end = k + 1;
    while (end < faces.size() && faces[end].nodes == faces[k].nodes) ++end;
    if (end - k > 2)
      throw InputError(
          fmt::format("{}: face ({} {} {}{}) is shared by {} elements (first {} and {}); a volume mesh "
                      "shares each face between at most two",
                      source, faces[k].nodes[0], faces[k].nodes[1], faces[k].nodes[2],
                      faces[k].nodes[3] >= 0 ? fmt::format(" {}", faces[k].nodes[3]) : "", end - k, faces[k].element,
                      faces[k + 1].element));
    if (end - k == 2) {
      m_face_neighbors[first_face(std::size_t(faces[k].element)) + faces[k].face] = faces[k + 1].element;
      m_face_neighbors[first_face(std::size_t(faces[k + 1].element)) + faces[k + 1].face] = faces[k].element;
    } else {
      m_boundary_faces.push_back({faces[k].element, faces[k].face});
    }
    k = end;
  }
  std::sort(m_boundary_faces.begin(), m_boundary_faces.end(), [](const BoundaryFace& a, const BoundaryFace& b) {
    return a.element != b.element ? a.element < b.element : a.face < b.face;
  });
  if (m_types_present.size() > 1 ||
      (m_type != ElementType::Tet4 && m_type != ElementType::Tet10 && m_type != ElementType::Hex8))
    check_conformity(source);  // only a mesh with triangle and quadrilateral faces can mismatch them

  for (const BoundaryFace& bf : m_boundary_faces) {
    const auto nodes = element_nodes(static_cast<std::size_t>(bf.element));
    visit_element(element_type(static_cast<std::size_t>(bf.element)), [&](auto element) {
      using Element = decltype(element);
      for (int c = 0; c < Element::kFaceSizes[bf.face]; ++c)
        m_boundary_nodes.push_back(nodes[Element::kFaces[bf.face][c]]);
      if constexpr (std::same_as<Element, Tet10>)
        for (int edge : Element::kFaceEdges[bf.face]) m_boundary_nodes.push_back(nodes[Tet10::mid_edge_node(edge)]);
    });
  }
  std::sort(m_boundary_nodes.begin(), m_boundary_nodes.end());
  m_boundary_nodes.erase(std::unique(m_boundary_nodes.begin(), m_boundary_nodes.end()), m_boundary_nodes.end());

  for (std::size_t e = 0; e < m_num_elements; ++e) {
    const auto t = element_nodes(e);
    visit_element(element_type(e), [&](auto element) {
      for (const auto& edge : decltype(element)::kEdges)
        m_edges.push_back({std::min(t[edge[0]], t[edge[1]]), std::max(t[edge[0]], t[edge[1]])});
    });
  }
  std::sort(m_edges.begin(), m_edges.end());
  m_edges.erase(std::unique(m_edges.begin(), m_edges.end()), m_edges.end());

  if (!is_mixed() && (m_type == ElementType::Tet4 || m_type == ElementType::Tet10)) {
    m_tets.reserve(m_num_elements);
    for (std::size_t e = 0; e < m_num_elements; ++e) {
      const auto t = element_nodes(e);
      m_tets.push_back({t[0], t[1], t[2], t[3]});
    }
  }
}

void Mesh::check_conformity(const std::string& source) const {
  // Two elements meet conformingly where the face of one is the face of the other. A triangle
  // over three corners of a quadrilateral is not: the two faces overlap, and each is left on the
  // boundary with a crack between the elements that the slicer would image as outside.
  struct Triangle {
    std::array<std::int32_t, 3> nodes;
    BoundaryFace face;
  };
  std::vector<Triangle> triangles;
  for (const BoundaryFace& bf : m_boundary_faces) {
    const std::array<std::int32_t, 4> c = face_corners(bf.element, bf.face);
    if (c[3] >= 0) continue;
    std::array<std::int32_t, 3> key{c[0], c[1], c[2]};
    std::sort(key.begin(), key.end());
    triangles.push_back({key, bf});
  }
  if (triangles.empty()) return;
  std::sort(triangles.begin(), triangles.end(), [](const Triangle& a, const Triangle& b) { return a.nodes < b.nodes; });
  for (const BoundaryFace& bf : m_boundary_faces) {
    const std::array<std::int32_t, 4> c = face_corners(bf.element, bf.face);
    if (c[3] < 0) continue;
    for (int skip = 0; skip < 4; ++skip) {
      std::array<std::int32_t, 3> key{};
      for (int k = 0, n = 0; k < 4; ++k)
        if (k != skip) key[static_cast<std::size_t>(n++)] = c[static_cast<std::size_t>(k)];
      std::sort(key.begin(), key.end());
      const auto hit =
          std::lower_bound(triangles.begin(), triangles.end(), key,
                           [](const Triangle& t, const std::array<std::int32_t, 3>& k) { return t.nodes < k; });
      if (hit == triangles.end() || hit->nodes != key) continue;
      const auto e = static_cast<std::size_t>(bf.element), other = static_cast<std::size_t>(hit->face.element);
      throw InputError(fmt::format(
          "{}: the mesh does not conform: quadrilateral face ({} {} {} {}) of element {} ({}) and triangular face "
          "({} {} {}) of element {} ({}) overlap instead of matching; a quadrilateral face must meet a "
          "quadrilateral one (a pyramid joins a hexahedron to tets)",
          source, c[0], c[1], c[2], c[3], e, element_type_name(element_type(e)), key[0], key[1], key[2], other,
          element_type_name(element_type(other))));
    }
  }
}

std::array<std::int32_t, 4> Mesh::face_corners(std::int32_t e, int f) const {
  const auto t = element_nodes(static_cast<std::size_t>(e));
  return visit_element(element_type(static_cast<std::size_t>(e)), [&](auto element) {
    using Element = decltype(element);
    std::array<std::int32_t, 4> corners{-1, -1, -1, -1};
    for (int c = 0; c < Element::kFaceSizes[f]; ++c) corners[c] = t[Element::kFaces[f][c]];
    return corners;
  });
}

Mesh Mesh::from_grid(const UnstructuredGrid& grid, const std::string& source) {
  if (grid.num_cells() == 0) throw InputError(fmt::format("{}: the mesh has no elements", source));
  std::vector<ElementType> types;
  types.reserve(grid.num_cells());
  std::vector<std::int32_t> connectivity;
  connectivity.reserve(grid.connectivity.size());
  for (std::size_t c = 0; c < grid.num_cells(); ++c) {
    const ElementType type = type_from_vtk(grid.cell_types[c], c, source);
    const int expected = warpslice::nodes_per_element(type);
    const std::int64_t first = grid.cell_offsets[c];
    const std::int64_t count = grid.cell_offsets[c + 1] - first;
    if (count != expected)
      throw InputError(fmt::format("{}: cell {} of VTK type {} has {} nodes, expected {}", source, c,
                                   grid.cell_types[c], count, expected));
    for (int k = 0; k < expected; ++k) {
      const std::int64_t id = grid.connectivity[first + k];
      if (id < 0 || id >= static_cast<std::int64_t>(grid.points.size()))
        throw InputError(fmt::format("{}: cell {} refers to point {}, but point ids run from 0 to {}", source, c, id,
                                     grid.points.size() - 1));
      connectivity.push_back(static_cast<std::int32_t>(id));
    }
    types.push_back(type);
  }
  Mesh mesh(grid.points, std::move(types), std::move(connectivity), source);
  if (auto it = grid.cell_data.find("material_id"); it != grid.cell_data.end()) {
    std::vector<std::int32_t> labels;
    labels.reserve(it->second.values.size());
    for (double v : it->second.values) labels.push_back(static_cast<std::int32_t>(std::lround(v)));
    if (it->second.components != 1)
      throw InputError(
          fmt::format("{}: cell data material_id must have 1 component, has {}", source, it->second.components));
    mesh.set_labels(std::move(labels), source);
  }
  return mesh;
}

void Mesh::set_labels(std::vector<std::int32_t> labels, const std::string& source) {
  if (labels.size() != m_num_elements)
    throw InputError(fmt::format("{}: expected {} element labels (one per element) but got {}", source, m_num_elements,
                                 labels.size()));
  m_labels = std::move(labels);
}

std::pair<Vec3, Vec3> Mesh::rest_bounds() const {
  Vec3 lo = m_rest_nodes.front(), hi = lo;
  for (const Vec3& x : m_rest_nodes) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  return {lo, hi};
}

std::vector<Vec3> deformed_nodes(const Mesh& mesh, const DataArray& displacement, const std::string& source) {
  if (displacement.components != 3)
    throw InputError(
        fmt::format("{}: displacement must have 3 components per node, has {}", source, displacement.components));
  if (displacement.num_tuples() != mesh.num_nodes())
    throw InputError(fmt::format("{}: expected {} displacement vectors (one per node) but got {}", source,
                                 mesh.num_nodes(), displacement.num_tuples()));
  std::vector<Vec3> x(mesh.num_nodes());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3 u(displacement.values[3 * n], displacement.values[3 * n + 1], displacement.values[3 * n + 2]);
    if (!u.allFinite())
      throw InputError(
          fmt::format("{}: the displacement of node {} (values {} to {}) is not all finite numbers ({}, {}, {})",
                      source, n, 3 * n, 3 * n + 2, u.x(), u.y(), u.z()));
    x[n] = mesh.rest_nodes()[n] + u;
  }
  return x;
}

std::string describe_elements(const Mesh& mesh) {
  if (!mesh.is_mixed()) return element_type_plural(mesh.element_type());
  std::string counts;
  for (const ElementType type : mesh.types_present())
    counts += fmt::format("{}{} {}", counts.empty() ? "" : ", ", mesh.num_elements_of(type), element_type_plural(type));
  return fmt::format("mixed elements ({})", counts);
}

UnstructuredGrid to_unstructured_grid(const Mesh& mesh) {
  UnstructuredGrid g;
  g.points.assign(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  g.cell_offsets.reserve(mesh.num_elements() + 1);
  g.cell_offsets.push_back(0);
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    const auto t = mesh.element_nodes(e);
    g.connectivity.insert(g.connectivity.end(), t.begin(), t.end());
    g.cell_offsets.push_back(static_cast<std::int64_t>(g.connectivity.size()));
    g.cell_types.push_back(static_cast<std::uint8_t>(vtk_cell_type(mesh.element_type(e))));
  }
  if (!mesh.labels().empty()) {
    DataArray& labels = g.cell_data["material_id"];
    labels.values.assign(mesh.labels().begin(), mesh.labels().end());
  }
  return g;
}

}  // namespace warpslice
