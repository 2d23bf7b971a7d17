// Frames of hexahedra, wedges, pyramids and a conforming mix of them with tets against the exact
// oracle of exact_slice_oracle.hpp. The deformations move every node at random, boundary nodes
// too, so faces are curved, cut patterns occur that no convex cell has, and the strong ones fold
// cells.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <iostream>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "exact_slice_oracle.hpp"
#include "test_meshes.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/element_registry.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/pyr5.hpp"
#include "warpslice/elements/wedge6.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

namespace warpslice {
namespace {

using testing::compare_with_oracle;
using testing::distorted;
using testing::OracleComparison;

struct Tally {
  OracleComparison total;
  void add(const OracleComparison& c) {
    total.inside += c.inside, total.missed += c.missed, total.wrong_element += c.wrong_element;
    total.outside_given += c.outside_given, total.folded_cut += c.folded_cut;
    total.inverted_reported += c.inverted_reported, total.unresolved += c.unresolved,
        total.hull_pixels += c.hull_pixels;
  }
};

ImagePlane random_plane(std::mt19937_64& rng, const Vec3& centre, double spread, double spacing, std::int64_t n) {
  std::normal_distribution<double> normal;
  const Vec3 u(normal(rng), normal(rng), normal(rng)), v(normal(rng), normal(rng), normal(rng));
  const Vec3 at = centre + spread * Vec3(normal(rng), normal(rng), normal(rng));
  return testing::plane_through(at, u, v, spacing, n);
}

// A conforming mix of every linear type (mixed_box_mesh): hexahedra, pyramids with tets on the
// boundary, wedges.
struct Mixed {
  static constexpr const char* kPlural = "mixed elements";
};

// 5 mm cells, as the scene of the issue that found the holes: hexahedra, the same cells split
// into two wedges or six pyramids, and the box in thirds of hexahedra, pyramids and wedges.
template <class Element>
Mesh box_of(double cell) {
  if constexpr (std::same_as<Element, Mixed>) return mixed_box_mesh({5, 5, 5}, Vec3::Constant(cell), Vec3::Zero());
  const Mesh hexahedra = structured_hex_mesh({5, 5, 5}, Vec3::Constant(cell), Vec3::Zero());
  if constexpr (std::same_as<Element, Wedge6>)
    return wedge_mesh(hexahedra);
  else if constexpr (std::same_as<Element, Pyr5>)
    return pyramid_mesh(hexahedra);
  else
    return hexahedra;
}

template <class Element>
class SlicerCurvedExactness : public ::testing::Test {};
using CurvedTypes = ::testing::Types<Hex8, Wedge6, Pyr5, Mixed>;
TYPED_TEST_SUITE(SlicerCurvedExactness, CurvedTypes);

TYPED_TEST(SlicerCurvedExactness, MildAndStrongRandomDistortionsAtEveryAngleLoseNoPixel) {
  using Element = TypeParam;
  const double cell = 5.0;
  const Mesh mesh = box_of<Element>(cell);
  std::mt19937_64 rng(2026);
  for (const double jitter : {0.12, 0.25, 0.4}) {
    Tally tally;
    for (int trial = 0; trial < 6; ++trial) {
      const std::vector<Vec3> x = distorted(mesh, cell, jitter, 100 + static_cast<std::uint64_t>(trial));
      tally.add(compare_with_oracle(mesh, x, random_plane(rng, Vec3::Constant(12.5), 3.0, 0.45, 72)));
    }
    const OracleComparison& t = tally.total;
    std::cout << Element::kPlural << " jittered by " << jitter << " of the cell, 6 planes: " << t.inside
              << " pixels inside, " << t.missed << " lost, " << t.wrong_element << " in the wrong element, "
              << t.hull_pixels << " found outside every corner section, " << t.folded_cut
              << " folded cut cells (sampled), " << t.inverted_reported << " reported inverted, " << t.unresolved
              << " flagged unresolved (none inside)\n";
    EXPECT_GT(t.inside, 10000);
    EXPECT_EQ(t.missed, 0);
    EXPECT_EQ(t.wrong_element, 0);
    EXPECT_EQ(t.outside_given, 0);
    // Where cells fold, a pixel within about 1e-4 of a cell's image may defeat the bracketing
    // search without lying in it: flagged (-2), never given the background silently. The oracle
    // has checked above that none of them lies inside.
    if (jitter < 0.3) {
      EXPECT_EQ(t.unresolved, 0);
    }
    EXPECT_GE(t.inverted_reported, t.folded_cut);
    if (jitter < 0.2) {
      EXPECT_EQ(t.inverted_reported, 0) << "a mildly distorted box has no folded cell";
    }
    if (jitter > 0.3) {
      EXPECT_GT(t.folded_cut, 0) << "the strongest distortion was meant to fold cells";
    }
  }
}

}  // namespace
}  // namespace warpslice
