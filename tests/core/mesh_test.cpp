#include "warpslice/core/mesh.hpp"

#include <gtest/gtest.h>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

std::vector<Vec3> unit_tet_nodes() { return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}; }

TEST(Mesh, BoxMeshHasConsistentAdjacency) {
  const Mesh mesh = testing::box_mesh(3, 2, 2);
  EXPECT_EQ(mesh.num_elements(), 3u * 2 * 2 * 6);
  EXPECT_EQ(mesh.num_nodes(), 4u * 3 * 3);
  EXPECT_EQ(mesh.num_reoriented(), mesh.num_elements() / 2);  // half of the Kuhn tets come negative
  // Each cube face is split into two triangles: boundary = 2 * surface squares.
  EXPECT_EQ(mesh.boundary_faces().size(), 2u * 2 * (3 * 2 + 3 * 2 + 2 * 2));
  for (std::size_t e = 0; e < mesh.num_elements(); ++e)
    for (int f = 0; f < 4; ++f) {
      const std::int32_t n = mesh.face_neighbor(static_cast<std::int32_t>(e), f);
      if (n < 0) continue;
      int back = 0;
      for (int g = 0; g < 4; ++g) back += mesh.face_neighbor(n, g) == static_cast<std::int32_t>(e);
      EXPECT_EQ(back, 1);
    }
  for (const auto& t : mesh.tets()) {
    const auto x = mesh.rest_nodes();
    EXPECT_GT(Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]), 0.0);
  }
  // Euler characteristic of a ball: V - E + F - T = 1.
  const std::int64_t faces = (4 * static_cast<std::int64_t>(mesh.num_elements()) +
                              static_cast<std::int64_t>(mesh.boundary_faces().size())) / 2;
  EXPECT_EQ(static_cast<std::int64_t>(mesh.num_nodes()) - static_cast<std::int64_t>(mesh.edges().size()) + faces -
                static_cast<std::int64_t>(mesh.num_elements()),
            1);
}

TEST(Mesh, RejectsIndexOutOfRange) {
  try {
    Mesh(unit_tet_nodes(), {{0, 1, 2, 7}}, "bad.vtu");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.vtu: element 0 refers to node 7"), std::string::npos) << e.what();
  }
}

TEST(Mesh, RejectsRepeatedNode) {
  EXPECT_THROW(Mesh(unit_tet_nodes(), {{0, 1, 1, 3}}), InputError);
}

TEST(Mesh, RejectsZeroVolume) {
  std::vector<Vec3> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_THROW(Mesh(flat, {{0, 1, 2, 3}}), InputError);
}

TEST(Mesh, RejectsNonFiniteCoordinate) {
  auto nodes = unit_tet_nodes();
  nodes[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Mesh(nodes, {{0, 1, 2, 3}}), InputError);
}

TEST(Mesh, RejectsFaceSharedByThreeElements) {
  std::vector<Vec3> nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {0.3, 0.3, 2}};
  EXPECT_THROW(Mesh(nodes, {{0, 1, 2, 3}, {0, 1, 2, 4}, {0, 1, 2, 5}}), InputError);
}

TEST(Mesh, ReorientsNegativeTets) {
  const Mesh mesh(unit_tet_nodes(), {{0, 2, 1, 3}});
  EXPECT_EQ(mesh.num_reoriented(), 1u);
  const auto& t = mesh.tets()[0];
  const auto x = mesh.rest_nodes();
  EXPECT_GT(Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]), 0.0);
}

TEST(Mesh, DeformedNodesRejectsNonFiniteDisplacement) {
  const Mesh mesh(unit_tet_nodes(), {{0, 1, 2, 3}});
  DataArray u{3, std::vector<double>(15, 0.0)};
  u.values[7] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(deformed_nodes(mesh, u, "d.vtu"), InputError);
  u.values.resize(12);
  EXPECT_THROW(deformed_nodes(mesh, u, "d.vtu"), InputError);
}

}  // namespace
}  // namespace warpslice
