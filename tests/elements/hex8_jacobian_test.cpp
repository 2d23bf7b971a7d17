// The hexahedron's fold test: its Bernstein coefficients reproduce det J, and its verdict agrees
// with det J sampled densely, on random cells, on cells that fold only inside, and on flat ones.
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/hex8_jacobian.hpp"

namespace warpslice {
namespace {

using Vec3 = Eigen::Vector3d;
using HexNodes = ElementNodes<Hex8>;

HexNodes unit_cube() {
  HexNodes x;
  for (int k = 0; k < 8; ++k) x[k] = Vec3(Hex8::kCorners[k][0], Hex8::kCorners[k][1], Hex8::kCorners[k][2]);
  return x;
}

HexNodes perturbed_cube(std::mt19937_64& rng, double amount) {
  std::uniform_real_distribution<double> u(-amount, amount);
  HexNodes x = unit_cube();
  for (Vec3& p : x) p += Vec3(u(rng), u(rng), u(rng));
  return x;
}

double bernstein(int k, double t) { return k == 0 ? (1 - t) * (1 - t) : k == 1 ? 2 * t * (1 - t) : t * t; }

double sampled_min(const HexNodes& x, int n) {
  double lowest = INFINITY;
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b)
      for (int c = 0; c <= n; ++c)
        lowest = std::min(lowest, map_jacobian<Hex8>(x, Vec3(a, b, c) / double(n)).determinant());
  return lowest;
}

TEST(Hex8Jacobian, BernsteinCoefficientsReproduceTheDeterminantEverywhere) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const HexNodes x = perturbed_cube(rng, 0.4);
    const auto c = hex8_jacobian_coefficients(x);
    for (int sample = 0; sample < 20; ++sample) {
      const Vec3 xi(unit(rng), unit(rng), unit(rng));
      double value = 0.0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k)
            value += c[i][j][k] * bernstein(i, xi.x()) * bernstein(j, xi.y()) * bernstein(k, xi.z());
      const double expected = map_jacobian<Hex8>(x, xi).determinant();
      EXPECT_NEAR(value, expected, 1e-12 * (1.0 + std::abs(expected)));
    }
  }
}

TEST(Hex8Jacobian, VerdictAgreesWithDenseSamplingOnRandomCells) {
  std::mt19937_64 rng(9);
  int valid = 0, folded = 0, folded_inside_only = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const HexNodes x = perturbed_cube(rng, 0.55);
    const double lowest = sampled_min(x, 24);
    double corners = INFINITY;
    for (const auto& k : Hex8::kCorners)
      corners = std::min(corners, map_jacobian<Hex8>(x, Vec3(k[0], k[1], k[2])).determinant());
    const bool positive = hex8_jacobian_is_positive(x);
    // The 24^3 grid can miss a fold thinner than its step: only clear cases are compared.
    if (lowest < -1e-3) {
      EXPECT_FALSE(positive) << "trial " << trial << ": sampled minimum " << lowest;
      ++folded;
      if (corners > 0.0) ++folded_inside_only;
    } else if (lowest > 1e-3) {
      EXPECT_TRUE(positive) << "trial " << trial << ": sampled minimum " << lowest;
      ++valid;
    }
  }
  EXPECT_GT(valid, 100);
  EXPECT_GT(folded, 100);
  EXPECT_GT(folded_inside_only, 0) << "no cell positive at all corners but folded inside was drawn";
  std::cout << valid << " valid, " << folded << " folded (" << folded_inside_only
            << " of them positive at every corner) of 3000 random cells\n";
}

TEST(Hex8Jacobian, FlatAndMirroredCellsAreNotPositive) {
  HexNodes flat = unit_cube();
  for (Vec3& p : flat) p.z() = 0.0;
  EXPECT_FALSE(hex8_jacobian_is_positive(flat));
  HexNodes mirrored = unit_cube();
  for (Vec3& p : mirrored) p.x() = -p.x();
  EXPECT_FALSE(hex8_jacobian_is_positive(mirrored));
  EXPECT_TRUE(hex8_jacobian_is_positive(unit_cube()));
}

}  // namespace
}  // namespace warpslice
