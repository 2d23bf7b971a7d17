#include "warpslice/meshing/structured_mesh.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/tet4.hpp"

namespace warpslice {
namespace {

// Grid sizes a structured mesh can hold: node and element ids are 32-bit.
void check_structured_cells(const std::array<int, 3>& cells, const Vec3& cell, int elements_per_cell) {
  const auto [nx, ny, nz] = cells;
  if (nx < 1 || ny < 1 || nz < 1 || !(cell.minCoeff() > 0.0))
    throw InputError(
        fmt::format("structured mesh: need at least one cell of positive size per axis, got {} x {} x {}", nx, ny, nz));
  const double nodes = double(nx + 1) * double(ny + 1) * double(nz + 1);
  const double elements = double(nx) * double(ny) * double(nz) * elements_per_cell;
  constexpr double kLimit = 2e8;  // far below the 32-bit id range, and about 30 GiB of elements
  if (nodes > kLimit || elements > kLimit)
    throw InputError(
        fmt::format("structured mesh: {} x {} x {} cells make {:.3g} nodes and {:.3g} elements, more than "
                    "the {:.0e} a mesh may hold",
                    nx, ny, nz, nodes, elements, kLimit));
}

}  // namespace

Mesh structured_tet_mesh(const std::array<int, 3>& cells, const Vec3& cell, const Vec3& origin,
                         const std::function<bool(int, int, int)>& keep) {
  const auto [nx, ny, nz] = cells;
  check_structured_cells(cells, cell, 6);
  std::vector<Vec3> nodes;
  nodes.reserve(std::size_t(nx + 1) * (ny + 1) * (nz + 1));
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) nodes.push_back(origin + cell.cwiseProduct(Vec3(i, j, k)));
  auto id = [&, nx = nx, ny = ny](int i, int j, int k) {
    return static_cast<std::int32_t>(i + (nx + 1) * (j + (ny + 1) * k));
  };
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

Mesh structured_hex_mesh(const std::array<int, 3>& cells, const Vec3& cell, const Vec3& origin,
                         const std::function<bool(int, int, int)>& keep) {
  const auto [nx, ny, nz] = cells;
  check_structured_cells(cells, cell, 1);
  std::vector<std::int32_t> renumbered(std::size_t(nx + 1) * (ny + 1) * (nz + 1), -1);
  std::vector<Vec3> nodes;
  std::vector<std::int32_t> connectivity;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (keep && !keep(i, j, k)) continue;
        for (const auto& c : Hex8::kCorners) {
          const int a = i + c[0], b = j + c[1], d = k + c[2];
          std::int32_t& id = renumbered[a + (nx + 1) * (b + (ny + 1) * std::size_t(d))];
          if (id < 0) {
            id = static_cast<std::int32_t>(nodes.size());
            nodes.push_back(origin + cell.cwiseProduct(Vec3(a, b, d)));
          }
          connectivity.push_back(id);
        }
      }
  return Mesh(std::move(nodes), ElementType::Hex8, std::move(connectivity), "structured hexahedral mesh");
}

Mesh quadratic_tet_mesh(const Mesh& linear) {
  if (linear.is_mixed() || linear.element_type() != ElementType::Tet4)
    throw InputError(
        fmt::format("quadratic tet mesh: the input is made of {}, not linear tets", describe_elements(linear)));
  std::vector<Vec3> nodes(linear.rest_nodes().begin(), linear.rest_nodes().end());
  const auto edges = linear.edges();
  for (const auto& e : edges) nodes.push_back(0.5 * (nodes[e[0]] + nodes[e[1]]));
  std::vector<std::int32_t> connectivity;
  connectivity.reserve(10 * linear.num_elements());
  for (const Mesh::Tet& t : linear.tets()) {
    connectivity.insert(connectivity.end(), t.begin(), t.end());
    for (const auto& local : Tet4::kEdges) {
      const std::array<std::int32_t, 2> key{std::min(t[local[0]], t[local[1]]), std::max(t[local[0]], t[local[1]])};
      const auto at = std::lower_bound(edges.begin(), edges.end(), key) - edges.begin();
      connectivity.push_back(static_cast<std::int32_t>(linear.num_nodes() + static_cast<std::size_t>(at)));
    }
  }
  Mesh mesh(std::move(nodes), ElementType::Tet10, std::move(connectivity), "10-node tet mesh");
  if (!linear.labels().empty()) mesh.set_labels({linear.labels().begin(), linear.labels().end()}, "10-node tet mesh");
  return mesh;
}

namespace {

// Each hexahedron as `pieces` elements of `type`: split(nodes of the hexahedron, new node) appends
// their connectivity; the new node (one per hexahedron, numbered after the old ones) is made only
// when `centre` asks for it. Labels follow their hexahedron.
template <class Split>
Mesh split_hexahedra(const Mesh& hexahedra, ElementType type, int pieces, bool centre, const char* name,
                     Split&& split) {
  if (hexahedra.is_mixed() || hexahedra.element_type() != ElementType::Hex8)
    throw InputError(fmt::format("{}: the input is made of {}, not hexahedra", name, describe_elements(hexahedra)));
  std::vector<Vec3> nodes(hexahedra.rest_nodes().begin(), hexahedra.rest_nodes().end());
  std::vector<std::int32_t> connectivity;
  connectivity.reserve(hexahedra.num_elements() * static_cast<std::size_t>(pieces * nodes_per_element(type)));
  std::vector<std::int32_t> labels;
  for (std::size_t e = 0; e < hexahedra.num_elements(); ++e) {
    const auto h = hexahedra.element_nodes(e);
    std::int32_t added = -1;
    if (centre) {
      Vec3 c = Vec3::Zero();
      for (std::int32_t n : h) c += hexahedra.rest_nodes()[n];
      added = static_cast<std::int32_t>(nodes.size());
      nodes.push_back(c / 8.0);
    }
    split(h, added, connectivity);
    if (!hexahedra.labels().empty()) labels.insert(labels.end(), pieces, hexahedra.labels()[e]);
  }
  Mesh mesh(std::move(nodes), type, std::move(connectivity), name);
  if (!labels.empty()) mesh.set_labels(std::move(labels), name);
  return mesh;
}

}  // namespace

Mesh wedge_mesh(const Mesh& hexahedra) {
  // Bottom face 0-1-2-3 cut along 0-2, top face along 4-6: the cuts of two cells stacked in t
  // agree, so the wedges conform wherever the hexahedra did. VTK order: triangle 0-2-1 faces
  // away from 4-6-5.
  return split_hexahedra(hexahedra, ElementType::Wedge6, 2, false, "wedge mesh",
                         [](std::span<const std::int32_t> h, std::int32_t, std::vector<std::int32_t>& out) {
                           out.insert(out.end(), {h[0], h[2], h[1], h[4], h[6], h[5]});
                           out.insert(out.end(), {h[0], h[3], h[2], h[4], h[7], h[6]});
                         });
}

Mesh pyramid_mesh(const Mesh& hexahedra) {
  // Each face of the hexahedron, its corners reversed so that its normal points inwards, is the
  // base of a pyramid whose apex is the cell's centre.
  return split_hexahedra(hexahedra, ElementType::Pyr5, 6, true, "pyramid mesh",
                         [](std::span<const std::int32_t> h, std::int32_t apex, std::vector<std::int32_t>& out) {
                           for (const auto& face : Hex8::kFaces)
                             out.insert(out.end(), {h[face[3]], h[face[2]], h[face[1]], h[face[0]], apex});
                         });
}

Mesh mixed_mesh(const Mesh& hexahedra, const std::function<ElementType(std::size_t)>& kind) {
  constexpr const char* kName = "mixed mesh";
  if (hexahedra.is_mixed() || hexahedra.element_type() != ElementType::Hex8)
    throw InputError(fmt::format("{}: the input is made of {}, not hexahedra", kName, describe_elements(hexahedra)));
  std::vector<Vec3> nodes(hexahedra.rest_nodes().begin(), hexahedra.rest_nodes().end());
  std::vector<ElementType> types;
  std::vector<std::int32_t> connectivity;
  std::vector<std::int32_t> labels;
  const auto add = [&](std::size_t e, ElementType type, std::initializer_list<std::int32_t> element) {
    types.push_back(type);
    connectivity.insert(connectivity.end(), element);
    if (!hexahedra.labels().empty()) labels.push_back(hexahedra.labels()[e]);
  };
  for (std::size_t e = 0; e < hexahedra.num_elements(); ++e) {
    const auto h = hexahedra.element_nodes(e);
    switch (kind(e)) {
      case ElementType::Hex8: add(e, ElementType::Hex8, {h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7]}); break;
      case ElementType::Wedge6:  // as wedge_mesh
        add(e, ElementType::Wedge6, {h[0], h[2], h[1], h[4], h[6], h[5]});
        add(e, ElementType::Wedge6, {h[0], h[3], h[2], h[4], h[7], h[6]});
        break;
      case ElementType::Pyr5: {  // as pyramid_mesh; a base on the boundary has no neighbour to match
        Vec3 c = Vec3::Zero();
        for (std::int32_t n : h) c += hexahedra.rest_nodes()[n];
        const auto apex = static_cast<std::int32_t>(nodes.size());
        nodes.push_back(c / 8.0);
        for (int f = 0; f < Hex8::kNumFaces; ++f) {
          const auto& face = Hex8::kFaces[f];
          const std::int32_t q0 = h[face[3]], q1 = h[face[2]], q2 = h[face[1]], q3 = h[face[0]];
          if (hexahedra.face_neighbor(static_cast<std::int32_t>(e), f) >= 0) {
            add(e, ElementType::Pyr5, {q0, q1, q2, q3, apex});
          } else {
            add(e, ElementType::Tet4, {q0, q1, q2, apex});
            add(e, ElementType::Tet4, {q0, q2, q3, apex});
          }
        }
        break;
      }
      default:
        throw InputError(fmt::format("{}: hexahedron {} cannot become {}; choose hexahedra, wedges or pyramids", kName,
                                     e, element_type_plural(kind(e))));
    }
  }
  Mesh mesh(std::move(nodes), std::move(types), std::move(connectivity), kName);
  if (!labels.empty()) mesh.set_labels(std::move(labels), kName);
  return mesh;
}

Mesh mixed_box_mesh(const std::array<int, 3>& cells, const Vec3& cell, const Vec3& origin) {
  const Mesh hexahedra = structured_hex_mesh(cells, cell, origin);
  return mixed_mesh(hexahedra, [&](std::size_t e) {
    Vec3 c = Vec3::Zero();
    for (std::int32_t n : hexahedra.element_nodes(e)) c += hexahedra.rest_nodes()[n];
    const double third = (c.x() / 8.0 - origin.x()) / (cell.x() * cells[0]) * 3.0;
    return third < 1.0 ? ElementType::Hex8 : third < 2.0 ? ElementType::Pyr5 : ElementType::Wedge6;
  });
}

}  // namespace warpslice
