// The Catmull-Rom sampler against an independent Hermite-form tricubic evaluation, its
// interpolation of voxel centres, its exactness for quadratics, and the outside-hull rule.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test_meshes.hpp"
#include "warpslice/core/sampling.hpp"
#include "warpslice/core/slicer.hpp"

namespace warpslice {
namespace {

// Catmull-Rom as a cubic Hermite spline: values at 1 and 2, tangents by central differences.
double hermite(double p0, double p1, double p2, double p3, double t) {
  const double m1 = (p2 - p0) / 2, m2 = (p3 - p1) / 2;
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * p1 + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * p2 + (t3 - t2) * m2;
}

// Reference: interpolate along z, then y, then x (the sampler goes x first), the 4^3 stencil
// clamped to the grid.
double reference_tricubic(const Volume& v, const Vec3& q) {
  const auto& n = v.geometry().size;
  std::int64_t base[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    base[a] = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor(q[a])), std::max<std::int64_t>(n[a] - 2, 0));
    t[a] = q[a] - double(base[a]);
  }
  const auto at = [&](int a, std::int64_t i) { return std::clamp<std::int64_t>(i, 0, n[a] - 1); };
  double along_y[4];
  for (int di = 0; di < 4; ++di) {
    double along_z[4];
    for (int dj = 0; dj < 4; ++dj) {
      double p[4];
      for (int dk = 0; dk < 4; ++dk)
        p[dk] = v.value(at(0, base[0] - 1 + di), at(1, base[1] - 1 + dj), at(2, base[2] - 1 + dk));
      along_z[dj] = hermite(p[0], p[1], p[2], p[3], t[2]);
    }
    along_y[di] = hermite(along_z[0], along_z[1], along_z[2], along_z[3], t[1]);
  }
  return hermite(along_y[0], along_y[1], along_y[2], along_y[3], t[0]);
}

template <class F>
float sample_cubic(const Volume& v, const Vec3& q, F) {
  return with_sampler(v, Interpolation::Cubic, -1.0f, [&](const auto s) { return s(q.x(), q.y(), q.z()); });
}

TEST(CubicSampler, MatchesAnIndependentHermiteTricubic) {
  VolumeGeometry g;
  g.size = {7, 6, 5};
  const Volume v = testing::random_volume(g, 4);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 q(6 * u(rng), 5 * u(rng), 4 * u(rng));
    const double ref = reference_tricubic(v, q);
    EXPECT_NEAR(sample_cubic(v, q, 0), ref, 1e-4 * std::max(1.0, std::abs(ref))) << q.transpose();
  }
}

TEST(CubicSampler, InterpolatesVoxelCentresExactlyAndKeepsTheHullRule) {
  VolumeGeometry g;
  g.size = {5, 4, 3};
  const Volume v = testing::random_volume(g, 5);
  for (std::int64_t k = 0; k < 3; ++k)
    for (std::int64_t j = 0; j < 4; ++j)
      for (std::int64_t i = 0; i < 5; ++i)
        EXPECT_EQ(sample_cubic(v, Vec3(double(i), double(j), double(k)), 0), v.value(i, j, k));
  EXPECT_EQ(sample_cubic(v, Vec3(-1e-9, 1, 1), 0), -1.0f);
  EXPECT_EQ(sample_cubic(v, Vec3(4.0 + 1e-9, 1, 1), 0), -1.0f);
  EXPECT_EQ(sample_cubic(v, Vec3(2, 1, std::nan("")), 0), -1.0f);
}

TEST(CubicSampler, IsExactForQuadraticsAwayFromTheBorder) {
  VolumeGeometry g;
  g.size = {8, 8, 8};
  std::vector<float> voxels;
  const auto f = [](double x, double y, double z) { return 0.5 * x * x - 2.0 * y * z + 3.0 * z * z - x + 7.0; };
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) voxels.push_back(static_cast<float>(f(i, j, k)));
  const Volume v(g, std::move(voxels));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(1.0, 6.0);
  for (int k = 0; k < 500; ++k) {
    const Vec3 q(u(rng), u(rng), u(rng));
    EXPECT_NEAR(sample_cubic(v, q, 0), f(q.x(), q.y(), q.z()), 2e-4) << q.transpose();
  }
}

TEST(CubicSampler, SlicerWithCubicMatchesADirectCubicResampleUnderAnAffineDeformation) {
  const Mesh mesh = testing::box_mesh(4, 4, 4, 1.0, Vec3::Zero(), 0.2, 8);
  const Volume volume = testing::random_volume_over(mesh, 9);
  const Mat3 a = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix() * 1.1;
  const Vec3 b(0.2, -0.1, 0.3);
  std::vector<Vec3> x;
  for (const Vec3& X : mesh.rest_nodes()) x.push_back(a * X + b);
  const ImagePlane plane = testing::plane_through(a * Vec3(2, 2, 2) + b, Vec3(1, 0.2, 0), Vec3(0, 1, 0.3), 0.05, 60);
  Slicer slicer(mesh, volume);
  SliceOptions options;
  options.interpolation = Interpolation::Cubic;
  options.element_ids = true;
  SliceImage image;
  slicer.slice(plane, x, options, image);
  const Mat3 inverse = a.inverse();
  std::int64_t compared = 0;
  for (std::int64_t j = 0; j < 60; ++j)
    for (std::int64_t i = 0; i < 60; ++i) {
      if (image.element_ids[j * 60 + i] < 0) continue;
      const Vec3 rest = inverse * (plane.pixel_centre(double(i), double(j)) - b);
      const Vec3 q = volume.geometry().index_from_world(rest);
      EXPECT_NEAR(image.intensity[j * 60 + i], reference_tricubic(volume, q), 1e-3);
      ++compared;
    }
  EXPECT_GT(compared, 1000);
}

}  // namespace
}  // namespace warpslice
