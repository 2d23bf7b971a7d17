// The monomial form of the curved element maps against their shape-function sums, and the
// certified inverse map against the true preimage: whatever it certifies must be within the
// tolerance, and a looser tolerance must take fewer Newton steps.
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "warpslice/elements/certified_inverse_map.hpp"
#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/polynomial_map.hpp"
#include "warpslice/elements/pyr5.hpp"
#include "warpslice/elements/tet10.hpp"
#include "warpslice/elements/wedge6.hpp"

namespace warpslice {
namespace {

using Vec3 = Eigen::Vector3d;

// The reference element scaled to `size` mm, every node moved by up to `noise` of it.
template <class Element>
ElementNodes<Element> distorted(std::mt19937_64& rng, double size, double noise, const Vec3& offset) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ElementNodes<Element> x;
  for (int k = 0; k < Element::kNumNodes; ++k)
    x[k] = offset + size * (MonomialBasis<Element>::node(k) + noise * Vec3(u(rng), u(rng), u(rng)));
  return x;
}

// A random point of the reference element, away from its faces by `margin`.
template <class Element>
Vec3 inside(std::mt19937_64& rng, double margin) {
  std::uniform_real_distribution<double> u(margin, 1.0 - margin);
  for (;;) {
    const Vec3 xi(u(rng), u(rng), u(rng));
    if (Element::contains(xi, -margin)) return xi;
  }
}

template <class Element>
void expect_equal_to_shape_function_sums() {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const ElementNodes<Element> x = distorted<Element>(rng, 5.0, 0.15, Vec3(100.0, -40.0, 20.0));
    const PolynomialMap<Element> map(x);
    const Vec3 bounds = map.derivative_bounds();
    for (int k = 0; k < 20; ++k) {
      const Vec3 xi = inside<Element>(rng, 0.0);
      EXPECT_LT((map.point(xi) - map_point<Element>(x, xi)).norm(), 1e-12);
      const Eigen::Matrix3d j = map.jacobian(xi);
      EXPECT_LT((j - map_jacobian<Element>(x, xi)).norm(), 1e-12);
      for (int d = 0; d < 3; ++d) EXPECT_LE(j.col(d).norm(), bounds[d] * (1.0 + 1e-12));
      // The Jacobian's Lipschitz bound, between points up to half a cell outside (Newton's iterates).
      std::uniform_real_distribution<double> near(-0.5, 1.5);
      const Vec3 a(near(rng), near(rng), near(rng)), b(near(rng), near(rng), near(rng));
      const double change = (map.jacobian(a) - map.jacobian(b)).cwiseAbs().rowwise().sum().maxCoeff();
      EXPECT_LE(change, map.jacobian_lipschitz() * (a - b).cwiseAbs().maxCoeff() * (1.0 + 1e-12));
    }
    for (int k = 0; k < Element::kNumNodes; ++k)
      EXPECT_LT((map.point(MonomialBasis<Element>::node(k)) - x[k]).norm(), 1e-12) << "node " << k;
  }
}

TEST(PolynomialMap, Hex8EqualsItsShapeFunctionSums) { expect_equal_to_shape_function_sums<Hex8>(); }
TEST(PolynomialMap, Tet10EqualsItsShapeFunctionSums) { expect_equal_to_shape_function_sums<Tet10>(); }
TEST(PolynomialMap, Wedge6EqualsItsShapeFunctionSums) { expect_equal_to_shape_function_sums<Wedge6>(); }
TEST(PolynomialMap, Pyr5EqualsItsShapeFunctionSums) { expect_equal_to_shape_function_sums<Pyr5>(); }

TEST(PolynomialMap, AnAffineElementIsMappedExactly) {
  // Rounding the node-to-coefficient matrix to its integers keeps an undeformed grid cell exact.
  ElementNodes<Hex8> x;
  for (int k = 0; k < 8; ++k) x[k] = Vec3(2.0, 3.0, 4.0) + 0.5 * MonomialBasis<Hex8>::node(k);
  const PolynomialMap<Hex8> map(x);
  const Vec3 xi(0.25, 0.5, 0.75);
  EXPECT_EQ(map.point(xi), Vec3(2.125, 3.25, 4.375));
}

// The rest frame is the undistorted element, the deformed one distorted by `noise`: what
// certified_inverse_map certifies is checked against the preimage it came from.
// `loosest_steps`: the most Newton steps the 1000 points may take at the loosest tolerance.
template <class Element>
void expect_certified_within_tolerance(double noise, int loosest_steps = 40 * 25 / 4) {
  std::mt19937_64 rng(11);
  const double size = 5.0;
  ElementNodes<Element> rest;
  for (int k = 0; k < Element::kNumNodes; ++k) rest[k] = size * MonomialBasis<Element>::node(k);
  const PolynomialMap<Element> rest_map(rest);
  const double rest_scale = rest_map.derivative_bounds().sum();
  std::normal_distribution<double> predictor_error(0.0, 1e-4);
  int previous_iterations = -1;
  for (const double tolerance : {1e-10, 1e-8, 1e-6, 1e-4, 1e-2}) {
    std::mt19937_64 same(5);
    int iterations = 0, certified = 0;
    double worst_ratio = 0.0;
    for (int trial = 0; trial < 40; ++trial) {
      const ElementNodes<Element> x = distorted<Element>(same, size, noise, Vec3(10.0, 20.0, 30.0));
      const PolynomialMap<Element> map(x);
      InverseNormHint hint;
      for (int k = 0; k < 25; ++k) {
        const Vec3 truth = inside<Element>(same, 0.1);
        const Vec3 p = map_point<Element>(x, truth);
        // A predictor as the slicer's: close to the answer, and the previous pixel's ||J^-1||.
        const Vec3 start = truth + Vec3(predictor_error(same), predictor_error(same), predictor_error(same));
        const CertifiedInverseResult r = certified_inverse_map<Element>(map, rest_scale, p, start, tolerance, hint);
        iterations += r.iterations;
        if (!r.certified) continue;
        ++certified;
        const double error = (rest_map.point(r.xi) - rest_map.point(truth)).norm();
        worst_ratio = std::max(worst_ratio, error / tolerance);
      }
    }
    EXPECT_EQ(certified, 40 * 25) << "tolerance " << tolerance;
    EXPECT_LE(worst_ratio, 1.0) << "tolerance " << tolerance << ": a certified point was off by more";
    if (previous_iterations >= 0) {
      EXPECT_LE(iterations, previous_iterations) << "tolerance " << tolerance;
    }
    previous_iterations = iterations;
  }
  // 1e-2 mm against a 1e-4 reference-unit predictor error (5e-4 mm): mostly no Newton step at all.
  std::cout << Element::kPlural << ", noise " << noise << ": " << previous_iterations
            << " Newton steps for 1000 points at 1e-2 mm\n";
  EXPECT_LT(previous_iterations, loosest_steps);
}

TEST(CertifiedInverseMap, Hex8CertifiesOnlyWhatIsWithinTheTolerance) {
  expect_certified_within_tolerance<Hex8>(0.05);
  expect_certified_within_tolerance<Hex8>(0.2);
}
TEST(CertifiedInverseMap, WedgesAndPyramidsCertifyOnlyWhatIsWithinTheTolerance) {
  // Their Lipschitz bounds are looser (a pyramid's map bends towards its apex), so the predictor
  // is certified less often without a step; every certified point is still within tolerance.
  expect_certified_within_tolerance<Wedge6>(0.05, 1000);
  expect_certified_within_tolerance<Wedge6>(0.15, 1000);
  expect_certified_within_tolerance<Pyr5>(0.05, 1000);
  expect_certified_within_tolerance<Pyr5>(0.15, 1000);
}
TEST(CertifiedInverseMap, Tet10CertifiesOnlyWhatIsWithinTheTolerance) {
  expect_certified_within_tolerance<Tet10>(0.05);
  expect_certified_within_tolerance<Tet10>(0.12);
}

TEST(CertifiedInverseMap, ANearlyDegenerateHexahedronWithAFarHintCertifiesOnlyWhatIsTrue) {
  // Corner 6 pushed most of the way towards corner 0: the Jacobian near it is small, so ||J^-1||
  // there is many times what it is at corner 0, where the hint is formed.
  ElementNodes<Hex8> rest, x;
  for (int k = 0; k < 8; ++k) rest[k] = x[k] = 4.0 * MonomialBasis<Hex8>::node(k);
  x[6] = Vec3(2.72, 2.72, 2.72);  // det J at corner 6: 2.56 of the cube's 64
  const PolynomialMap<Hex8> map(x), rest_map(rest);
  for (const auto& c : Hex8::kCorners) ASSERT_GT(map.jacobian(Vec3(c[0], c[1], c[2])).determinant(), 0.0);
  const double rest_scale = rest_map.derivative_bounds().sum();
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> corner(0.96, 0.99), perturbation(-1e-4, 1e-4), along(2e-3, 4e-3);
  int certified = 0;
  for (const double tolerance : {1e-8, 1e-5, 1e-3, 1e-2, 3e-2}) {
    for (int k = 0; k < 200; ++k) {
      const Vec3 truth(corner(rng), corner(rng), corner(rng));
      const Vec3 p = map.point(truth);
      InverseNormHint hint{map.jacobian(Vec3(0.05, 0.05, 0.05)).inverse().cwiseAbs().rowwise().sum().maxCoeff(),
                           Vec3(0.05, 0.05, 0.05)};
      // Off along (1, 1, 1), where the map is flattest near corner 6: a small residual hides a
      // large error, which only the Jacobian there (not the hint's) reveals.
      const Vec3 start =
          truth + along(rng) * Vec3::Ones() + Vec3(perturbation(rng), perturbation(rng), perturbation(rng));
      const CertifiedInverseResult r = certified_inverse_map<Hex8>(map, rest_scale, p, start, tolerance, hint);
      if (!r.certified) continue;
      ++certified;
      EXPECT_LE((rest_map.point(r.xi) - rest_map.point(truth)).norm(), tolerance) << "tolerance " << tolerance;
    }
  }
  EXPECT_GT(certified, 400);  // Newton still settles them
}

TEST(CertifiedInverseMap, AFlatElementIsNotCertified) {
  ElementNodes<Hex8> x;
  for (int k = 0; k < 8; ++k) {
    const Vec3 n = MonomialBasis<Hex8>::node(k);
    x[k] = Vec3(n.x(), n.y(), 0.0);  // every node in z = 0: a singular Jacobian everywhere
  }
  const PolynomialMap<Hex8> map(x);
  InverseNormHint hint;
  const CertifiedInverseResult r =
      certified_inverse_map<Hex8>(map, 3.0, Vec3(0.5, 0.5, 0.0), Hex8::centroid(), 1e-9, hint);
  EXPECT_FALSE(r.certified);
  EXPECT_EQ(hint.norm, 0.0);
}

}  // namespace
}  // namespace warpslice
