#include "warpslice/core/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <optional>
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
  build<Tet4>(source);
}

Mesh::Mesh(std::vector<Vec3> rest_nodes, ElementType type, std::vector<std::int32_t> connectivity,
           const std::string& source)
    : m_rest_nodes(std::move(rest_nodes)), m_type(type), m_connectivity(std::move(connectivity)) {
  if (m_connectivity.size() % static_cast<std::size_t>(warpslice::nodes_per_element(type)) != 0)
    throw InputError(fmt::format("{}: {} node ids do not make whole {} of {} nodes each", source, m_connectivity.size(),
                                 element_type_plural(type), warpslice::nodes_per_element(type)));
  visit_element(type, [&](auto element) { build<decltype(element)>(source); });
}

template <class Element>
void Mesh::build(const std::string& source) {
  constexpr int kN = Element::kNumNodes, kF = Element::kNumFaces;
  m_num_elements = m_connectivity.size() / kN;
  if (m_rest_nodes.empty()) throw InputError(fmt::format("{}: the mesh has no nodes", source));
  if (m_num_elements == 0) throw InputError(fmt::format("{}: the mesh has no elements", source));
  if (m_rest_nodes.size() > static_cast<std::size_t>(INT32_MAX) ||
      m_num_elements > static_cast<std::size_t>(INT32_MAX / kF))
    throw InputError(fmt::format("{}: too many nodes or elements", source));
  for (std::size_t n = 0; n < m_rest_nodes.size(); ++n)
    if (!m_rest_nodes[n].allFinite())
      throw InputError(fmt::format("{}: node {} has a non-finite coordinate ({}, {}, {})", source, n,
                                   m_rest_nodes[n].x(), m_rest_nodes[n].y(), m_rest_nodes[n].z()));

  const auto num_nodes = static_cast<std::int32_t>(m_rest_nodes.size());
  for (std::size_t e = 0; e < m_num_elements; ++e) {
    std::int32_t* t = m_connectivity.data() + kN * e;
    for (int k = 0; k < kN; ++k) {
      if (t[k] < 0 || t[k] >= num_nodes)
        throw InputError(fmt::format("{}: element {} refers to node {}, but node ids run from 0 to {}", source, e, t[k],
                                     num_nodes - 1));
      for (int l = 0; l < k; ++l)
        if (t[k] == t[l]) throw InputError(fmt::format("{}: element {} uses node {} twice", source, e, t[k]));
    }
    if (orient<Element>(m_rest_nodes, t, e, source)) ++m_num_reoriented;
  }

  // Faces: sort (sorted corner ids, element, local face) so that matching faces are adjacent.
  struct FaceKey {
    std::array<std::int32_t, 4> nodes;
    std::int32_t element;
    std::int32_t face;
  };
  std::vector<FaceKey> faces;
  faces.reserve(kF * m_num_elements);
  for (std::size_t e = 0; e < m_num_elements; ++e)
    for (int f = 0; f < kF; ++f) {
      std::array<std::int32_t, 4> key = face_corners(static_cast<std::int32_t>(e), f);
      // Insertion sort of the face's corners: a triangle's padding stays last.
      const int size = Element::kFaceSizes[f];
      for (int a = 1; a < size; ++a)
        for (int b = a; b > 0 && key[b - 1] > key[b]; --b) std::swap(key[b - 1], key[b]);
      faces.push_back({key, static_cast<std::int32_t>(e), f});
    }
  std::sort(faces.begin(), faces.end(), [](const FaceKey& a, const FaceKey& b) {
    return a.nodes != b.nodes ? a.nodes < b.nodes : a.element < b.element;
  });
  m_face_neighbors.assign(kF * m_num_elements, -1);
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
      m_face_neighbors[kF * faces[k].element + faces[k].face] = faces[k + 1].element;
      m_face_neighbors[kF * faces[k + 1].element + faces[k + 1].face] = faces[k].element;
    } else {
      m_boundary_faces.push_back({faces[k].element, faces[k].face});
    }
    k = end;
  }
  std::sort(m_boundary_faces.begin(), m_boundary_faces.end(), [](const BoundaryFace& a, const BoundaryFace& b) {
    return a.element != b.element ? a.element < b.element : a.face < b.face;
  });
  for (const BoundaryFace& bf : m_boundary_faces) {
    const auto nodes = element_nodes(static_cast<std::size_t>(bf.element));
    for (int c = 0; c < Element::kFaceSizes[bf.face]; ++c)
      m_boundary_nodes.push_back(nodes[Element::kFaces[bf.face][c]]);
    if constexpr (std::same_as<Element, Tet10>)
      for (int edge : Element::kFaceEdges[bf.face]) m_boundary_nodes.push_back(nodes[Tet10::mid_edge_node(edge)]);
  }
  std::sort(m_boundary_nodes.begin(), m_boundary_nodes.end());
  m_boundary_nodes.erase(std::unique(m_boundary_nodes.begin(), m_boundary_nodes.end()), m_boundary_nodes.end());

  m_edges.reserve(Element::kNumEdges * m_num_elements);
  for (std::size_t e = 0; e < m_num_elements; ++e) {
    const auto t = element_nodes(e);
    for (const auto& edge : Element::kEdges)
      m_edges.push_back({std::min(t[edge[0]], t[edge[1]]), std::max(t[edge[0]], t[edge[1]])});
  }
  std::sort(m_edges.begin(), m_edges.end());
  m_edges.erase(std::unique(m_edges.begin(), m_edges.end()), m_edges.end());

  if constexpr (std::same_as<typename Element::CornerElement, Tet4>) {
    m_tets.reserve(m_num_elements);
    for (std::size_t e = 0; e < m_num_elements; ++e) {
      const auto t = element_nodes(e);
      m_tets.push_back({t[0], t[1], t[2], t[3]});
    }
  }
}

std::array<std::int32_t, 4> Mesh::face_corners(std::int32_t e, int f) const {
  const auto t = element_nodes(static_cast<std::size_t>(e));
  return visit_element(m_type, [&](auto element) {
    using Element = decltype(element);
    std::array<std::int32_t, 4> corners{-1, -1, -1, -1};
    for (int c = 0; c < Element::kFaceSizes[f]; ++c) corners[c] = t[Element::kFaces[f][c]];
    return corners;
  });
}

Mesh Mesh::from_grid(const UnstructuredGrid& grid, const std::string& source) {
  if (grid.num_cells() == 0) throw InputError(fmt::format("{}: the mesh has no elements", source));
  const ElementType type = type_from_vtk(grid.cell_types[0], 0, source);
  const int expected = warpslice::nodes_per_element(type);
  std::vector<std::int32_t> connectivity;
  connectivity.reserve(grid.num_cells() * static_cast<std::size_t>(expected));
  for (std::size_t c = 0; c < grid.num_cells(); ++c) {
    const ElementType cell_type = type_from_vtk(grid.cell_types[c], c, source);
    if (cell_type != type)
      throw InputError(
          fmt::format("{}: cell {} is a {} but cell 0 is a {}: warpslice reads one element type per mesh, "
                      "and mixed meshes are not supported yet",
                      source, c, element_type_name(cell_type), element_type_name(type)));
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
  }
  Mesh mesh(grid.points, type, std::move(connectivity), source);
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
          fmt::format("{}: displacement of node {} is not finite ({}, {}, {})", source, n, u.x(), u.y(), u.z()));
    x[n] = mesh.rest_nodes()[n] + u;
  }
  return x;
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
    g.cell_types.push_back(static_cast<std::uint8_t>(vtk_cell_type(mesh.element_type())));
  }
  if (!mesh.labels().empty()) {
    DataArray& labels = g.cell_data["material_id"];
    labels.values.assign(mesh.labels().begin(), mesh.labels().end());
  }
  return g;
}

}  // namespace warpslice
