#include "warpslice/elements/tet4.hpp"

#include <random>

#include <gtest/gtest.h>

namespace warpslice {
namespace {

using Vec3 = Eigen::Vector3d;

TEST(Tet4, ShapeFunctionsArePartitionOfUnityAndKronecker) {
  const Vec3 corners[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector4d n = Tet4::shape_functions(corners[k]);
    for (int l = 0; l < 4; ++l) EXPECT_DOUBLE_EQ(n[l], k == l ? 1.0 : 0.0);
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 2);
  for (int s = 0; s < 100; ++s) EXPECT_NEAR(Tet4::shape_functions({u(rng), u(rng), u(rng)}).sum(), 1.0, 1e-14);
}

TEST(Tet4, GradientsMatchFiniteDifferences) {
  const Vec3 xi(0.2, 0.3, 0.1);
  const double h = 1e-6;
  const auto g = Tet4::shape_gradients();
  for (int d = 0; d < 3; ++d) {
    Vec3 step = Vec3::Zero();
    step[d] = h;
    const Eigen::Vector4d fd = (Tet4::shape_functions(xi + step) - Tet4::shape_functions(xi - step)) / (2 * h);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(g(k, d), fd[k], 1e-9);
  }
}

TEST(Tet4, BarycentricRoundTripsThroughShapeFunctions) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int s = 0; s < 50; ++s) {
    Vec3 x[4];
    for (auto& c : x) c = Vec3(u(rng), u(rng), u(rng));
    if (std::abs(Tet4::six_signed_volume(x[0], x[1], x[2], x[3])) < 1e-3) continue;
    const Eigen::Vector4d l(0.1, 0.2, 0.3, 0.4);
    const Vec3 p = l[0] * x[0] + l[1] * x[1] + l[2] * x[2] + l[3] * x[3];
    const Eigen::Vector4d back = Tet4::barycentric(p, x[0], x[1], x[2], x[3]);
    EXPECT_LT((back - l).norm(), 1e-10);
  }
}

TEST(Tet4, FacesPointOutwardsAndUseTheirEdges) {
  const Vec3 x[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const Vec3 centroid = 0.25 * (x[0] + x[1] + x[2] + x[3]);
  for (int f = 0; f < 4; ++f) {
    const auto& c = Tet4::kFaces[f];
    const Vec3 normal = (x[c[1]] - x[c[0]]).cross(x[c[2]] - x[c[0]]);
    EXPECT_GT(normal.dot(x[c[0]] - centroid), 0.0) << "face " << f;
    for (int e : Tet4::kFaceEdges[f]) {
      const auto& edge = Tet4::kEdges[e];
      int hits = 0;
      for (int k : c) hits += (k == edge[0]) + (k == edge[1]);
      EXPECT_EQ(hits, 2) << "face " << f << " edge " << e;
    }
  }
}

TEST(Tet4, ReferenceVolumeIsOneSixth) {
  EXPECT_DOUBLE_EQ(Tet4::six_signed_volume({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 1.0);
}

}  // namespace
}  // namespace warpslice

namespace warpslice {
namespace {

using Vec3 = Eigen::Vector3d;

TEST(Tet4Stiffness, IsSymmetricAnnihilatesRigidMotionsAndGivesTheStrainEnergy) {
  const Vec3 x[4] = {{0.1, 0, 0}, {1.2, 0.1, 0}, {0.2, 0.9, 0.1}, {0.3, 0.2, 1.1}};
  const double lambda = 2.0, mu = 1.5;
  const auto k = Tet4::linear_elastic_stiffness(x[0], x[1], x[2], x[3], lambda, mu);
  EXPECT_LT((k - k.transpose()).norm(), 1e-12 * k.norm());
  // Translations and infinitesimal rotations carry no force.
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Matrix<double, 12, 1> t = Eigen::Matrix<double, 12, 1>::Zero(), r = t;
    Vec3 w = Vec3::Zero();
    w[axis] = 1;
    for (int n = 0; n < 4; ++n) {
      t[3 * n + axis] = 1;
      r.segment<3>(3 * n) = w.cross(x[n]);
    }
    EXPECT_LT((k * t).norm(), 1e-12);
    EXPECT_LT((k * r).norm(), 1e-12);
  }
  // A uniform strain eps: energy 1/2 u^T K u = V (lambda/2 tr(eps)^2 + mu eps:eps).
  Eigen::Matrix3d grad;
  grad << 0.01, 0.002, 0, 0.002, -0.003, 0.001, 0, 0.001, 0.004;
  Eigen::Matrix<double, 12, 1> u;
  for (int n = 0; n < 4; ++n) u.segment<3>(3 * n) = grad * x[n];
  const Eigen::Matrix3d eps = 0.5 * (grad + grad.transpose());
  const double volume = Tet4::six_signed_volume(x[0], x[1], x[2], x[3]) / 6.0;
  const double expected = volume * (0.5 * lambda * eps.trace() * eps.trace() + mu * (eps.array() * eps.array()).sum());
  EXPECT_NEAR(0.5 * u.dot(k * u), expected, 1e-12 * expected);
}

}  // namespace
}  // namespace warpslice
