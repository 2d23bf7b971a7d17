// The vectorized span kernels give bit for bit the images of the scalar loop, for every voxel
// type, nearest and trilinear, on grids with an axis of one voxel, on planes that leave the
// grid, graze its last index exactly or run along it, and through the slicer on a deformed mesh.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include <fmt/format.h>

#include "test_meshes.hpp"
#include "warpslice/core/sampling.hpp"
#include "warpslice/core/slicer.hpp"

namespace warpslice {
namespace {

// The scalar kernel for a scope, then whatever was chosen before.
struct ScalarKernelScope {
  SpanKernel before = span_kernel();
  ScalarKernelScope() { set_span_kernel(SpanKernel::Scalar); }
  ~ScalarKernelScope() { set_span_kernel(before); }
};

template <class Voxel>
Volume typed_volume(const VolumeGeometry& g, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Voxel> v(static_cast<std::size_t>(g.num_voxels()));
  if constexpr (std::is_floating_point_v<Voxel>) {
    std::uniform_real_distribution<float> u(-1000.0f, 3000.0f);
    for (Voxel& x : v) x = u(rng);
  } else {
    std::uniform_int_distribution<long> u(std::numeric_limits<Voxel>::min(), std::numeric_limits<Voxel>::max());
    for (Voxel& x : v) x = static_cast<Voxel>(u(rng));
  }
  return Volume(g, std::move(v), "span kernel volume");
}

VolumeGeometry grid(Index3 size, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n;
  VolumeGeometry g;
  g.size = size;
  g.spacing = {0.7, 0.9, 1.1};
  g.direction = Eigen::AngleAxisd(0.3, Vec3(n(rng), n(rng), n(rng)).normalized()).toRotationMatrix();
  g.origin = Vec3(n(rng), n(rng), n(rng));
  return g;
}

// Planes through the grid's box in random directions, some reaching well past it, plus one in
// the grid's own axes whose rows run exactly along index y = 0 and z = last.
std::vector<ImagePlane> planes_over(const VolumeGeometry& g, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n;
  const Vec3 extent = g.spacing.cwiseProduct(Vec3(double(g.size[0]), double(g.size[1]), double(g.size[2])));
  const Vec3 centre = g.origin + g.direction * (0.5 * (extent - g.spacing));
  std::vector<ImagePlane> planes;
  for (int k = 0; k < 12; ++k) {
    const Vec3 shift = 0.3 * extent.norm() * Vec3(n(rng), n(rng), n(rng));
    ImagePlane p = testing::plane_through(centre + shift, Vec3(n(rng), n(rng), n(rng)), Vec3(n(rng), n(rng), n(rng)),
                                          extent.norm() / 30.0, 45);
    p.size = {37 + k, 29};  // widths that leave every remainder of four
    planes.push_back(p);
  }
  ImagePlane along;
  along.u = g.direction.col(0);
  along.v = g.direction.col(2);
  along.spacing = {g.spacing[0] / 3.0, g.spacing[2]};
  along.size = {3 * g.size[0] + 2, g.size[2] + 1};
  along.origin = g.origin;
  planes.push_back(along);
  return planes;
}

void expect_bit_identical(const SliceImage& scalar, const SliceImage& best, const std::string& what) {
  ASSERT_EQ(scalar.intensity.size(), best.intensity.size()) << what;
  std::size_t differing = 0;
  for (std::size_t k = 0; k < scalar.intensity.size(); ++k)
    differing += std::memcmp(&scalar.intensity[k], &best.intensity[k], sizeof(float)) != 0;
  EXPECT_EQ(differing, 0u) << what << ": " << differing << " of " << scalar.intensity.size() << " pixels differ";
}

template <class Voxel>
void check_affine_reslice(const char* type) {
  int seed = 1;
  for (const Index3 size : {Index3{13, 11, 9}, Index3{13, 1, 9}, Index3{2, 2, 2}, Index3{1, 1, 7}}) {
    const VolumeGeometry g = grid(size, seed);
    const Volume volume = typed_volume<Voxel>(g, seed);
    for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear}) {
      SliceOptions o;
      o.interpolation = interp;
      o.background = -7.5f;
      o.threads = 1;
      int plane_number = 0;
      for (const ImagePlane& plane : planes_over(g, seed)) {
        SliceImage scalar, best;
        {
          ScalarKernelScope scope;
          affine_reslice(volume, plane, o, scalar);
        }
        affine_reslice(volume, plane, o, best);
        expect_bit_identical(scalar, best,
                             fmt::format("{} {}x{}x{} {} plane {}", type, size[0], size[1], size[2],
                                         interpolation_name(interp), plane_number++));
      }
    }
    ++seed;
  }
}

TEST(SpanKernel, AffineResliceIsBitIdenticalToTheScalarLoop) {
  if (std::string(best_span_kernel_name()) == "scalar")
    GTEST_SKIP() << "this CPU has no AVX2: only the scalar kernel runs";
  check_affine_reslice<std::uint8_t>("uint8");
  check_affine_reslice<std::int16_t>("int16");
  check_affine_reslice<std::uint16_t>("uint16");
  check_affine_reslice<float>("float");
}

TEST(SpanKernel, SlicerIsBitIdenticalToTheScalarLoop) {
  if (std::string(best_span_kernel_name()) == "scalar")
    GTEST_SKIP() << "this CPU has no AVX2: only the scalar kernel runs";
  const Mesh mesh = testing::box_mesh(6, 6, 6, 1.5, Vec3::Zero(), 0.2, 5);
  std::mt19937_64 rng(3);
  const std::vector<Vec3> deformed = testing::smooth_deformation(mesh, rng, 0.4);
  const Volume volume = typed_volume<std::int16_t>(grid({24, 22, 20}, 4), 4);
  Slicer slicer(mesh, volume);
  for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear})
    for (int threads : {1, 2}) {
      SliceOptions o;
      o.interpolation = interp;
      o.threads = threads;
      o.element_ids = true;
      const ImagePlane plane =
          testing::plane_through(Vec3(4.5, 4.5, 4.5), Vec3(1, 0.2, 0.1), Vec3(0.1, 0.3, 1), 0.05, 203);
      SliceImage scalar, best;
      {
        ScalarKernelScope scope;
        slicer.slice(plane, deformed, o, scalar);
      }
      slicer.slice(plane, deformed, o, best);
      expect_bit_identical(scalar, best, fmt::format("slicer {} threads {}", interpolation_name(interp), threads));
      EXPECT_EQ(scalar.element_ids, best.element_ids);
      EXPECT_GT(slicer.stats().pixels_inside, 10000);
    }
}

}  // namespace
}  // namespace warpslice
