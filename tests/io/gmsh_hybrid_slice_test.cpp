// The hybrid mesh Gmsh made of tests/data/gmsh/hybrid.geo (hexahedra, prisms, tets and the
// pyramids Gmsh joins them with), distorted at random and sliced at random angles, against the
// exact oracle: a real mesher's mixed mesh loses no pixel either.
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "exact_slice_oracle.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/io/mesh_file.hpp"

namespace warpslice {
namespace {

TEST(GmshHybridSlice, RandomDistortionsAndPlanesLoseNoPixelAcrossTheTypes) {
  const auto path = std::filesystem::path(WARPSLICE_TEST_DATA) / "gmsh" / "hybrid_ascii.msh";
  const Mesh mesh = Mesh::from_grid(read_mesh_file(path), path.string());
  ASSERT_EQ(mesh.types_present().size(), 4u);
  std::mt19937_64 rng(23);
  std::normal_distribution<double> normal;
  for (const double jitter : {0.1, 0.2}) {
    testing::OracleComparison total;
    for (int trial = 0; trial < 6; ++trial) {
      // Gmsh's cells are about 0.5 mm: jitter is a fraction of that, on every node.
      const std::vector<Vec3> x = testing::distorted(mesh, 0.5, jitter, 40 + static_cast<std::uint64_t>(trial));
      const Vec3 u(normal(rng), normal(rng), normal(rng)), v(normal(rng), normal(rng), normal(rng));
      const Vec3 at = Vec3(0.9, 0.5, 0.9) + 0.25 * Vec3(normal(rng), normal(rng), normal(rng));
      const testing::OracleComparison c =
          testing::compare_with_oracle(mesh, x, testing::plane_through(at, u, v, 0.04, 64));
      total.inside += c.inside, total.missed += c.missed, total.wrong_element += c.wrong_element;
      total.outside_given += c.outside_given, total.unresolved += c.unresolved, total.hull_pixels += c.hull_pixels;
      total.folded_cut += c.folded_cut;
    }
    std::cout << "Gmsh hybrid mesh jittered by " << jitter << " of 0.5 mm, 6 planes: " << total.inside
              << " pixels inside, " << total.missed << " lost, " << total.wrong_element << " in the wrong element, "
              << total.hull_pixels << " found outside every corner section, " << total.folded_cut
              << " folded cut cells, " << total.unresolved << " flagged unresolved\n";
    EXPECT_GT(total.inside, 4000);
    EXPECT_EQ(total.missed, 0);
    EXPECT_EQ(total.wrong_element, 0);
    EXPECT_EQ(total.outside_given, 0);
    EXPECT_EQ(total.unresolved, 0);
  }
}

}  // namespace
}  // namespace warpslice
