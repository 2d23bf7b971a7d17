// Under an affine deformation the slice must equal a direct resample of I0 through the inverse
// affine map: identical for nearest, within 1e-5 of the intensity range for trilinear.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test_meshes.hpp"
#include "warpslice/core/slicer.hpp"

namespace warpslice {
namespace {

// Distance of a continuous index from the nearest rounding tie (k + 0.5) on any axis.
double distance_to_rounding_tie(const Vec3& q) {
  double d = 1.0;
  for (int a = 0; a < 3; ++a) d = std::min(d, std::abs(q[a] - std::floor(q[a]) - 0.5));
  return d;
}

TEST(SlicerAffine, MatchesDirectResampleThroughTheInverseMap) {
  std::mt19937_64 rng(77);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0, 1);
  // An oblique, anisotropic volume frame, as MetaImage and NIfTI files give.
  VolumeGeometry g;
  g.size = {23, 19, 17};
  g.spacing = {0.45, 0.55, 0.6};
  g.direction = Eigen::AngleAxisd(0.4, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
  g.origin = Vec3(0.5, 0.5, 0.5) - g.direction * g.spacing.asDiagonal() * Vec3(11, 9, 8) + Vec3(4, 4, 4);
  const Volume volume = testing::random_volume(g, 3);
  // Not a structured binding: clang 14 (the ThreadSanitizer build) cannot capture one in a lambda.
  const float value_span = volume.value_range().second - volume.value_range().first;
  const Mesh mesh = testing::box_mesh(5, 5, 5, 1.6, Vec3(0.2, 0.2, 0.2), 0.2, 21);
  Slicer slicer(mesh, volume);

  std::int64_t compared = 0, outside_volume = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Mat3 a = Mat3::Identity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a(r, c) += 0.25 * normal(rng);
    if (a.determinant() < 0.3) continue;
    // x = a X + t, and back (core_test links the core alone: no models' analytic fields here).
    const Vec3 t(normal(rng), normal(rng), normal(rng));
    const Mat3 a_inverse = a.inverse();
    const struct {
      Mat3 a, a_inverse;
      Vec3 t;
      Vec3 deformed(const Vec3& rest) const { return a * rest + t; }
      Vec3 rest(const Vec3& deformed) const { return a_inverse * (deformed - t); }
    } field{a, a_inverse, t};
    std::vector<Vec3> x;
    for (const Vec3& rest : mesh.rest_nodes()) x.push_back(field.deformed(rest));
    ImagePlane p;
    p.u = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
    p.v = Vec3(normal(rng), normal(rng), normal(rng));
    p.v = (p.v - p.v.dot(p.u) * p.u).normalized();
    p.spacing = {0.07 + 0.1 * unit(rng), 0.07 + 0.1 * unit(rng)};
    p.size = {64, 48};
    p.origin = field.deformed(Vec3(4, 4, 4) + Vec3(normal(rng), normal(rng), normal(rng))) -
               0.5 * (p.spacing[0] * 63 * p.u + p.spacing[1] * 47 * p.v);
    for (const auto interp : {Interpolation::Nearest, Interpolation::Linear}) {
      SliceOptions options;
      options.interpolation = interp;
      options.element_ids = true;
      options.rest_points = true;
      options.background = -1.0f;
      SliceImage image;
      slicer.slice(p, x, options, image);
      with_sampler(volume, interp, -1.0f, [&](auto sample) {
        for (std::int64_t j = 0; j < p.size[1]; ++j)
          for (std::int64_t i = 0; i < p.size[0]; ++i) {
            const std::int64_t at = j * p.size[0] + i;
            if (image.element_ids[at] < 0) continue;
            const Vec3 rest = field.rest(p.pixel_centre(double(i), double(j)));
            const Vec3 q = g.index_from_world(rest);
            const Vec3 got(image.rest_points[3 * at], image.rest_points[3 * at + 1], image.rest_points[3 * at + 2]);
            ASSERT_LT((got - rest).norm(), 1e-9) << "rest position of pixel " << i << ", " << j;
            const float expected = sample(q.x(), q.y(), q.z());
            if (expected == -1.0f) ++outside_volume;
            if (interp == Interpolation::Nearest) {
              if (distance_to_rounding_tie(q) < 1e-9) continue;
              ASSERT_EQ(image.intensity[at], expected) << "pixel " << i << ", " << j;
            } else if (std::abs(image.intensity[at] - expected) > 1e-5 * value_span) {
              // Only a pixel within rounding of the voxel-centre hull may flip to background.
              const bool at_hull = (q.array() < 1e-9).any() || ((Vec3(22, 18, 16) - q).array() < 1e-9).any();
              ASSERT_TRUE(at_hull) << "pixel " << i << ", " << j << ": " << image.intensity[at] << " vs " << expected;
            }
            ++compared;
          }
      });
    }
  }
  EXPECT_GT(compared, 50000);
  EXPECT_GT(outside_volume, 0);  // some planes run partly outside the volume
}

TEST(SlicerAffine, AffineResliceIsTheIdentityDeformationSlice) {
  VolumeGeometry g;
  g.size = {20, 20, 20};
  g.spacing = {0.5, 0.5, 0.5};
  const Volume volume = testing::random_volume(g, 5);
  const Mesh mesh = testing::box_mesh(4, 4, 4, 2.5, Vec3(-0.1, -0.1, -0.1), 0.1, 2);
  Slicer slicer(mesh, volume);
  ImagePlane p;
  p.origin = {1, 1.3, 4.2};
  p.u = Vec3(1, 0.1, 0.2).normalized();
  p.v = p.u.cross(Vec3(0, 0, 1)).normalized();
  p.spacing = {0.11, 0.13};
  p.size = {60, 50};
  SliceOptions options;
  SliceImage sliced, resliced;
  slicer.slice(p, {mesh.rest_nodes().begin(), mesh.rest_nodes().end()}, options, sliced);
  affine_reslice(volume, p, options, resliced);
  double worst = 0;
  for (std::size_t n = 0; n < sliced.intensity.size(); ++n)
    worst = std::max(worst, double(std::abs(sliced.intensity[n] - resliced.intensity[n])));
  EXPECT_LT(worst, 1e-3);
}

}  // namespace
}  // namespace warpslice
