// The exact positivity test of the Jacobian of wedges and pyramids against dense sampling: it
// never calls an element positive where a sample is not, and where it finds a fold between the
// samples a finer grid finds the determinant at or near zero.
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "warpslice/elements/jacobian_positivity.hpp"

namespace warpslice {
namespace {

using Vec3 = Eigen::Vector3d;

template <class Element>
ElementNodes<Element> reference() {
  ElementNodes<Element> x;
  for (int k = 0; k < Element::kNumNodes; ++k)
    x[k] = Vec3(Element::kCorners[k][0], Element::kCorners[k][1], Element::kCorners[k][2]);
  return x;
}

// Smallest det J over a grid of 1 / n steps of the reference cell, relative to the reference
// element's; a pyramid's divided by (1 - t)^2, the factor every pyramid shares.
template <class Element>
double sampled_min(const ElementNodes<Element>& x, int n) {
  double lowest = INFINITY;
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b)
      for (int c = 0; c <= n; ++c) {
        Vec3 xi = Vec3(a, b, c) / n;
        if (!Element::contains(xi)) continue;
        double scale = 1.0;
        if constexpr (requires { Element::kApex; }) {
          xi.z() = 0.5 * xi.z();  // q(r, s) does not depend on t
          scale = 1.0 / ((1.0 - xi.z()) * (1.0 - xi.z()));
        }
        lowest = std::min(lowest, scale * map_jacobian<Element>(x, xi).determinant());
      }
  return lowest;
}

template <class Element>
void compare_with_sampling() {
  const ElementNodes<Element> unit = reference<Element>();
  EXPECT_TRUE(jacobian_is_positive<Element>(unit));
  ElementNodes<Element> mirrored;
  for (int k = 0; k < Element::kNumNodes; ++k) mirrored[k] = unit[Element::kMirror[k]];
  EXPECT_FALSE(jacobian_is_positive<Element>(mirrored));

  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int positive = 0, folded = 0, folded_between_samples = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double noise = trial < 200 ? 0.15 : 0.45;
    ElementNodes<Element> x = unit;
    for (Vec3& p : x) p += noise * Vec3(u(rng), u(rng), u(rng));
    const bool exact = jacobian_is_positive<Element>(x, 4096);
    const double coarse = sampled_min<Element>(x, 8);
    if (coarse <= 0.0) {
      EXPECT_FALSE(exact) << Element::kName << " " << trial << ": called positive, sampled " << coarse;
    }
    if (exact) {
      ++positive;
    } else {
      ++folded;
      if (coarse > 0.0) {
        ++folded_between_samples;
        EXPECT_LT(sampled_min<Element>(x, 64), 1e-3 * coarse) << Element::kName << " " << trial;
      }
    }
  }
  std::cout << Element::kPlural << ": " << positive << " positive, " << folded << " folded, " << folded_between_samples
            << " of them between the 1/8 samples\n";
  EXPECT_GT(positive, 150);
  EXPECT_GT(folded, 20);
}

TEST(JacobianPositivity, WedgesAgreeWithDenseSampling) { compare_with_sampling<Wedge6>(); }
TEST(JacobianPositivity, PyramidsAgreeWithDenseSampling) { compare_with_sampling<Pyr5>(); }

TEST(JacobianPositivity, AWedgeFoldedInsideIsFoldedThoughItsCornersArePositive) {
  // The top triangle turned half a turn and tilted: along the upright edge from corner 0,
  // det J = (1 - 2t)^2 - t (1 - 2t) / 2, positive at both ends and negative just below t = 1/2.
  ElementNodes<Wedge6> x = reference<Wedge6>();
  x[3] = Vec3(0.5, 0.0, 1.0), x[4] = Vec3(0.5, -1.0, 1.0), x[5] = Vec3(-0.5, 0.0, 2.0);
  for (const auto& c : Wedge6::kCorners)
    EXPECT_GT(map_jacobian<Wedge6>(x, Vec3(c[0], c[1], c[2])).determinant(), 0.0) << "corner";
  EXPECT_LT(map_jacobian<Wedge6>(x, Vec3(0.0, 0.0, 0.45)).determinant(), 0.0);
  EXPECT_FALSE(jacobian_is_positive<Wedge6>(x));
}

}  // namespace
}  // namespace warpslice
