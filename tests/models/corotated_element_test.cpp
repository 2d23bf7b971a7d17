// The corotated element of every type against finite differences of its own energy: the force
// is the energy's exact gradient (which holds only at the stationary rotation for 10-node tets
// and hexahedra), the tangent the force's exact derivative, and rigid motions cost nothing.
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "corotated_element.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/tet10.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/models/material.hpp"

namespace warpslice::models_detail {
namespace {

template <class Element>
typename CorotatedElement<Element>::Nodes reference_nodes() {
  typename CorotatedElement<Element>::Nodes x;
  if constexpr (std::is_same_v<Element, Hex8>) {
    for (int k = 0; k < 8; ++k)
      x.col(k) = Eigen::Vector3d(Hex8::kCorners[k][0], Hex8::kCorners[k][1], Hex8::kCorners[k][2]);
  } else {
    x.template leftCols<4>() << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
    if constexpr (std::is_same_v<Element, Tet10>)
      for (int e = 0; e < 6; ++e) x.col(4 + e) = 0.5 * (x.col(Tet10::kEdges[e][0]) + x.col(Tet10::kEdges[e][1]));
  }
  return x;
}

template <class Element>
struct Case {
  using Corotated = CorotatedElement<Element>;
  typename Corotated::Nodes rest, deformed;
  Corotated element;

  // A distorted rest element (curved for 10-node tets), stiffness at nu = 0.45, and a deformed
  // state: a large rotation of a stretched, sheared and non-affinely perturbed element.
  static Case make(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.08, 0.08);
    typename Corotated::Nodes rest = 2.0 * reference_nodes<Element>();
    for (int k = 0; k < Corotated::kNodes; ++k) rest.col(k) += Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    ElementNodes<Element> nodes;
    for (int k = 0; k < Corotated::kNodes; ++k) nodes[k] = rest.col(k);
    const Material gel{"gel", 15.0, 0.45};
    const auto k = linear_elastic_stiffness<Element>(nodes, gel.lambda(), gel.mu());
    Eigen::Matrix3d stretch;
    stretch << 1.15, 0.12, -0.05, 0.02, 0.9, 0.08, -0.04, 0.06, 1.05;
    const Eigen::Matrix3d q = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1.0, 0.5).normalized()).toRotationMatrix();
    typename Corotated::Nodes x = q * stretch * rest;
    for (int n = 0; n < Corotated::kNodes; ++n)
      x.col(n) += Eigen::Vector3d(0.3 + 2 * jitter(rng), jitter(rng), 2 * jitter(rng));
    return Case{rest, x, Corotated(rest, k)};
  }
};

template <class Element>
class CorotatedElementTest : public ::testing::Test {};
using ElementTypes = ::testing::Types<Tet4, Tet10, Hex8>;
TYPED_TEST_SUITE(CorotatedElementTest, ElementTypes);

TYPED_TEST(CorotatedElementTest, ForceIsTheGradientOfTheEnergy) {
  using Corotated = CorotatedElement<TypeParam>;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto c = Case<TypeParam>::make(seed);
    const auto at = c.element.evaluate(c.deformed);
    ASSERT_GT(at.energy, 0.0);
    const double h = 1e-6;
    double worst = 0.0, scale = at.force.cwiseAbs().maxCoeff();
    for (int d = 0; d < Corotated::kDofs; ++d) {
      auto plus = c.deformed, minus = c.deformed;
      plus(d % 3, d / 3) += h;
      minus(d % 3, d / 3) -= h;
      const double difference = (c.element.evaluate(plus).energy - c.element.evaluate(minus).energy) / (2 * h);
      worst = std::max(worst, std::abs(difference - at.force[d]));
    }
    EXPECT_LT(worst, 1e-6 * scale) << "seed " << seed;
  }
}

TYPED_TEST(CorotatedElementTest, TangentIsTheDerivativeOfTheForce) {
  using Corotated = CorotatedElement<TypeParam>;
  for (std::uint64_t seed : {4u, 5u}) {
    const auto c = Case<TypeParam>::make(seed);
    const typename Corotated::Matrix tangent = c.element.tangent(c.deformed, false);
    const double h = 1e-6;
    double worst = 0.0;
    for (int d = 0; d < Corotated::kDofs; ++d) {
      auto plus = c.deformed, minus = c.deformed;
      plus(d % 3, d / 3) += h;
      minus(d % 3, d / 3) -= h;
      const typename Corotated::Vector column =
          (c.element.evaluate(plus).force - c.element.evaluate(minus).force) / (2 * h);
      worst = std::max(worst, (column - tangent.col(d)).cwiseAbs().maxCoeff());
    }
    const double scale = tangent.cwiseAbs().maxCoeff();
    EXPECT_LT(worst, 1e-6 * scale) << "seed " << seed;
    // R K R^T alone is not the derivative: the rotation's own derivative matters at this strain.
    const typename Corotated::Matrix positive = c.element.tangent(c.deformed, true);
    EXPECT_GT((positive - tangent).cwiseAbs().maxCoeff(), 100 * worst) << "seed " << seed;
  }
}

TYPED_TEST(CorotatedElementTest, RigidMotionIsStressFree) {
  const auto c = Case<TypeParam>::make(6);
  const Eigen::Matrix3d q = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
  typename CorotatedElement<TypeParam>::Nodes moved = q * c.rest;
  const Eigen::Vector3d shift(4, -1, 2);
  moved.colwise() += shift;
  const auto at = c.element.evaluate(moved);
  const double scale = c.element.stiffness().cwiseAbs().maxCoeff();
  EXPECT_LT(at.force.cwiseAbs().maxCoeff(), 1e-12 * scale);
  EXPECT_LT(at.energy, 1e-12 * scale * shift.squaredNorm());  // rounding of K y for y the shift
  EXPECT_LT((at.rotation - q).norm(), 1e-12);
}

}  // namespace
}  // namespace warpslice::models_detail
