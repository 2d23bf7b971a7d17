// The polar rotation against an independent SVD of the same matrices: general, inverted, flat.
#include "warpslice/models/polar_rotation.hpp"

#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace warpslice {
namespace {

// The closest proper rotation by SVD: U diag(1, 1, det(U V^T)) V^T.
Eigen::Matrix3d closest_rotation(const Eigen::Matrix3d& f) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(f, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d signs(1.0, 1.0, (svd.matrixU() * svd.matrixV().transpose()).determinant());
  return svd.matrixU() * signs.asDiagonal() * svd.matrixV().transpose();
}

void expect_rotation(const Eigen::Matrix3d& r) {
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-13);
}

TEST(PolarRotation, EqualsTheSvdRotationForStretchedInvertedAndFlatGradients) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 3000; ++trial) {
    const Eigen::Matrix3d q =
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized().toRotationMatrix();
    Eigen::Matrix3d stretch = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 9; ++k) stretch(k / 3, k % 3) += (trial % 3 == 0 ? 0.05 : 0.4) * normal(rng);
    if (trial % 5 == 0) stretch.col(trial % 3) *= -1.0;         // inverted element
    if (trial % 7 == 0) stretch.col(2) = 0.5 * stretch.col(0);  // flat element (det 0)
    if (trial % 11 == 0) stretch.col(1) *= 1e-9;                // needle
    const Eigen::Matrix3d f = 3.0 * q * stretch;
    const Eigen::Matrix3d r = polar_rotation(f);
    expect_rotation(r);
    const Eigen::Matrix3d reference = closest_rotation(f);
    // Flat gradients have no unique rotation; there both must be proper rotations that leave the
    // symmetric factor R^T F as close to positive semi-definite as the SVD's.
    if (std::abs(f.determinant()) > 1e-6 * std::pow(f.norm(), 3))
      EXPECT_LT((r - reference).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    else
      EXPECT_NEAR((r.transpose() * f).trace(), (reference.transpose() * f).trace(), 1e-9 * f.norm());
  }
}

TEST(PolarRotation, IsExactForRotationsAndARotationForZero) {
  const Eigen::Matrix3d q = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_LT((polar_rotation(q) - q).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((polar_rotation(7.0 * q) - q).cwiseAbs().maxCoeff(), 1e-15);
  expect_rotation(polar_rotation(Eigen::Matrix3d::Zero()));
}

}  // namespace
}  // namespace warpslice
