#include "warpslice/core/mesh.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/elements/tet4.hpp"

namespace warpslice {
namespace {

// Below this |6V| / L^3 (L the longest edge) a tet counts as flat: no map back to rest exists.
constexpr double kFlatTolerance = 1e-14;

constexpr int kVtkTetra = 10;
constexpr int kVtkQuadraticTetra = 24;

}  // namespace

Mesh::Mesh(std::vector<Vec3> rest_nodes, std::vector<Tet> tets, const std::string& source)
    : m_rest_nodes(std::move(rest_nodes)), m_tets(std::move(tets)) {
  if (m_rest_nodes.empty()) throw InputError(fmt::format("{}: the mesh has no nodes", source));
  if (m_tets.empty()) throw InputError(fmt::format("{}: the mesh has no elements", source));
  if (m_rest_nodes.size() > static_cast<std::size_t>(INT32_MAX) || m_tets.size() > static_cast<std::size_t>(INT32_MAX / 4))
    throw InputError(fmt::format("{}: too many nodes or elements", source));
  for (std::size_t n = 0; n < m_rest_nodes.size(); ++n)
    if (!m_rest_nodes[n].allFinite())
      throw InputError(fmt::format("{}: node {} has a non-finite coordinate ({}, {}, {})", source, n,
                                   m_rest_nodes[n].x(), m_rest_nodes[n].y(), m_rest_nodes[n].z()));

  const auto num_nodes = static_cast<std::int32_t>(m_rest_nodes.size());
  for (std::size_t e = 0; e < m_tets.size(); ++e) {
    Tet& t = m_tets[e];
    for (int k = 0; k < 4; ++k) {
      if (t[k] < 0 || t[k] >= num_nodes)
        throw InputError(fmt::format("{}: element {} refers to node {}, but node ids run from 0 to {}", source, e,
                                     t[k], num_nodes - 1));
      for (int l = 0; l < k; ++l)
        if (t[k] == t[l])
          throw InputError(fmt::format("{}: element {} uses node {} twice ({} {} {} {})", source, e, t[k], t[0],
                                       t[1], t[2], t[3]));
    }
    const Vec3 &x0 = m_rest_nodes[t[0]], &x1 = m_rest_nodes[t[1]], &x2 = m_rest_nodes[t[2]], &x3 = m_rest_nodes[t[3]];
    double longest = 0.0;
    for (const auto& edge : Tet4::kEdges)
      longest = std::max(longest, (m_rest_nodes[t[edge[0]]] - m_rest_nodes[t[edge[1]]]).norm());
    const double six_volume = Tet4::six_signed_volume(x0, x1, x2, x3);
    if (!(std::abs(six_volume) > kFlatTolerance * longest * longest * longest))
      throw InputError(fmt::format("{}: element {} (nodes {} {} {} {}) has zero volume", source, e, t[0], t[1], t[2],
                                   t[3]));
    if (six_volume < 0.0) {
      std::swap(t[1], t[2]);
      ++m_num_reoriented;
    }
  }

  // Faces: sort (sorted node triple, element, local face) so that matching faces are adjacent.
  struct FaceKey {
    std::array<std::int32_t, 3> nodes;
    std::int32_t element;
    std::int32_t face;
  };
  std::vector<FaceKey> faces;
  faces.reserve(4 * m_tets.size());
  for (std::size_t e = 0; e < m_tets.size(); ++e)
    for (int f = 0; f < 4; ++f) {
      std::array<std::int32_t, 3> key{m_tets[e][Tet4::kFaces[f][0]], m_tets[e][Tet4::kFaces[f][1]],
                                      m_tets[e][Tet4::kFaces[f][2]]};
      std::sort(key.begin(), key.end());
      faces.push_back({key, static_cast<std::int32_t>(e), f});
    }
  std::sort(faces.begin(), faces.end(), [](const FaceKey& a, const FaceKey& b) {
    return a.nodes != b.nodes ? a.nodes < b.nodes : a.element < b.element;
  });
  m_face_neighbors.assign(4 * m_tets.size(), -1);
  for (std::size_t k = 0; k < faces.size();) {
    std::size_t end = k + 1;
    while (end < faces.size() && faces[end].nodes == faces[k].nodes) ++end;
    if (end - k > 2)
      throw InputError(fmt::format("{}: face ({} {} {}) is shared by {} elements (first {} and {}); a volume mesh "
                                   "shares each face between at most two",
                                   source, faces[k].nodes[0], faces[k].nodes[1], faces[k].nodes[2], end - k,
                                   faces[k].element, faces[k + 1].element));
    if (end - k == 2) {
      m_face_neighbors[4 * faces[k].element + faces[k].face] = faces[k + 1].element;
      m_face_neighbors[4 * faces[k + 1].element + faces[k + 1].face] = faces[k].element;
    } else {
      m_boundary_faces.push_back({faces[k].element, faces[k].face});
    }
    k = end;
  }
  std::sort(m_boundary_faces.begin(), m_boundary_faces.end(),
            [](const BoundaryFace& a, const BoundaryFace& b) { return a.element != b.element ? a.element < b.element : a.face < b.face; });
  for (const BoundaryFace& bf : m_boundary_faces)
    for (int c : Tet4::kFaces[bf.face]) m_boundary_nodes.push_back(m_tets[bf.element][c]);
  std::sort(m_boundary_nodes.begin(), m_boundary_nodes.end());
  m_boundary_nodes.erase(std::unique(m_boundary_nodes.begin(), m_boundary_nodes.end()), m_boundary_nodes.end());

  m_edges.reserve(6 * m_tets.size());
  for (const Tet& t : m_tets)
    for (const auto& edge : Tet4::kEdges)
      m_edges.push_back({std::min(t[edge[0]], t[edge[1]]), std::max(t[edge[0]], t[edge[1]])});
  std::sort(m_edges.begin(), m_edges.end());
  m_edges.erase(std::unique(m_edges.begin(), m_edges.end()), m_edges.end());
}

Mesh Mesh::from_grid(const UnstructuredGrid& grid, const std::string& source) {
  std::vector<Tet> tets;
  tets.reserve(grid.num_cells());
  for (std::size_t c = 0; c < grid.num_cells(); ++c) {
    const int type = grid.cell_types[c];
    const std::int64_t first = grid.cell_offsets[c];
    const std::int64_t count = grid.cell_offsets[c + 1] - first;
    const std::int64_t expected = type == kVtkTetra ? 4 : type == kVtkQuadraticTetra ? 10 : -1;
    if (expected < 0)
      throw InputError(fmt::format("{}: cell {} has VTK type {}; supported are 10 (tetra) and 24 (quadratic tetra, "
                                   "sliced by its corners)",
                                   source, c, type));
    if (count != expected)
      throw InputError(fmt::format("{}: cell {} of VTK type {} has {} nodes, expected {}", source, c, type, count,
                                   expected));
    Tet t;
    for (int k = 0; k < 4; ++k) {
      const std::int64_t id = grid.connectivity[first + k];
      if (id < 0 || id >= static_cast<std::int64_t>(grid.points.size()))
        throw InputError(fmt::format("{}: cell {} refers to point {}, but point ids run from 0 to {}", source, c, id,
                                     grid.points.size() - 1));
      t[k] = static_cast<std::int32_t>(id);
    }
    tets.push_back(t);
  }
  Mesh mesh(grid.points, std::move(tets), source);
  if (auto it = grid.cell_data.find("material_id"); it != grid.cell_data.end()) {
    std::vector<std::int32_t> labels;
    labels.reserve(it->second.values.size());
    for (double v : it->second.values) labels.push_back(static_cast<std::int32_t>(std::lround(v)));
    if (it->second.components != 1)
      throw InputError(fmt::format("{}: cell data material_id must have 1 component, has {}", source,
                                   it->second.components));
    mesh.set_labels(std::move(labels), source);
  }
  return mesh;
}

void Mesh::set_labels(std::vector<std::int32_t> labels, const std::string& source) {
  if (labels.size() != m_tets.size())
    throw InputError(fmt::format("{}: expected {} element labels (one per element) but got {}", source, m_tets.size(),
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
    throw InputError(fmt::format("{}: displacement must have 3 components per node, has {}", source,
                                 displacement.components));
  if (displacement.num_tuples() != mesh.num_nodes())
    throw InputError(fmt::format("{}: expected {} displacement vectors (one per node) but got {}", source,
                                 mesh.num_nodes(), displacement.num_tuples()));
  std::vector<Vec3> x(mesh.num_nodes());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3 u(displacement.values[3 * n], displacement.values[3 * n + 1], displacement.values[3 * n + 2]);
    if (!u.allFinite())
      throw InputError(fmt::format("{}: displacement of node {} is not finite ({}, {}, {})", source, n, u.x(), u.y(),
                                   u.z()));
    x[n] = mesh.rest_nodes()[n] + u;
  }
  return x;
}

UnstructuredGrid to_unstructured_grid(const Mesh& mesh) {
  UnstructuredGrid g;
  g.points.assign(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  g.cell_offsets.reserve(mesh.num_elements() + 1);
  g.cell_offsets.push_back(0);
  for (const Mesh::Tet& t : mesh.tets()) {
    g.connectivity.insert(g.connectivity.end(), t.begin(), t.end());
    g.cell_offsets.push_back(static_cast<std::int64_t>(g.connectivity.size()));
    g.cell_types.push_back(kVtkTetra);
  }
  if (!mesh.labels().empty()) {
    DataArray& labels = g.cell_data["material_id"];
    labels.values.assign(mesh.labels().begin(), mesh.labels().end());
  }
  return g;
}

Mesh structured_tet_mesh(const std::array<int, 3>& cells, const Vec3& cell, const Vec3& origin,
                         const std::function<bool(int, int, int)>& keep) {
  const auto [nx, ny, nz] = cells;
  if (nx < 1 || ny < 1 || nz < 1 || !(cell.minCoeff() > 0.0))
    throw InputError(fmt::format("structured mesh: need at least one cell of positive size per axis, got {} x {} x {}",
                                 nx, ny, nz));
  std::vector<Vec3> nodes;
  nodes.reserve(std::size_t(nx + 1) * (ny + 1) * (nz + 1));
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) nodes.push_back(origin + cell.cwiseProduct(Vec3(i, j, k)));
  auto id = [&](int i, int j, int k) { return static_cast<std::int32_t>(i + (nx + 1) * (j + (ny + 1) * k)); };
  // Paths from corner (0,0,0) to (1,1,1), one per order of the axes.
  constexpr int kPaths[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  std::vector<Mesh::Tet> tets;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (keep && !keep(i, j, k)) continue;
        for (const auto& path : kPaths) {
          int c[3] = {i, j, k};
          Mesh::Tet t;
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[path[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          tets.push_back(t);
        }
      }
  // Renumber so that only nodes of kept cells remain.
  std::vector<std::int32_t> renumbered(nodes.size(), -1);
  std::vector<Vec3> used;
  for (Mesh::Tet& t : tets)
    for (std::int32_t& n : t) {
      if (renumbered[n] < 0) {
        renumbered[n] = static_cast<std::int32_t>(used.size());
        used.push_back(nodes[n]);
      }
      n = renumbered[n];
    }
  return Mesh(std::move(used), std::move(tets), "structured mesh");
}

}  // namespace warpslice
