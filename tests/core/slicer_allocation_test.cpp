// A warm slicer makes no heap allocation per frame: after the first frames have sized its
// buffers, slicing new deformations of the same mesh through planes of the same size allocates
// nothing, on one thread or two, with element ids, rest points, a field of view, per-pixel
// undeforming (hexahedra) and a thick slab. This binary replaces the global operator new to count.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "test_meshes.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/core/pixel_mask.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

namespace warpslice {
namespace {

// A smooth deformation that changes with t, so each frame cuts a different set of elements.
std::vector<Vec3> deformed(const Mesh& mesh, double t) {
  std::vector<Vec3> x(mesh.num_nodes());
  for (std::size_t n = 0; n < x.size(); ++n) {
    const Vec3& p = mesh.rest_nodes()[n];
    x[n] = p + Vec3(0.6 * std::sin(0.3 * p.y() + t), 0.4 * std::cos(0.2 * p.x() - t),
                    -0.5 * std::sin(0.25 * p.x() + 0.5 * t));
  }
  return x;
}

ImagePlane oblique_plane() {
  ImagePlane plane;
  plane.origin = Vec3(1.0, 1.5, 8.0);
  plane.u = Vec3(1, 0.2, 0).normalized();
  plane.v = Vec3(-0.2, 1, 0.3).normalized();
  plane.spacing = {0.15, 0.15};
  plane.size = {96, 80};
  return plane;
}

struct Variant {
  const char* name;
  bool hexahedra;
  int threads;
  bool ids_and_rest_points;
  bool field_of_view;
  int slab_samples;
};

class WarmSlicer : public ::testing::TestWithParam<Variant> {};

TEST(AllocationCounter, CountsAnAllocation) {
  const long before = testing::allocations();
  auto* v = new std::vector<int>(100);
  EXPECT_GE(testing::allocations() - before, 2);
  delete v;
}

TEST_P(WarmSlicer, AllocatesNothingPerFrame) {
  const Variant v = GetParam();
  const Mesh mesh = v.hexahedra ? structured_hex_mesh({6, 6, 6}, Vec3(2.5, 2.5, 2.5), Vec3(0, 0, 0))
                                : structured_tet_mesh({6, 6, 6}, Vec3(2.5, 2.5, 2.5), Vec3(0, 0, 0));
  VolumeGeometry g;
  g.size = {32, 32, 32};
  g.spacing = Vec3(0.5, 0.5, 0.5);
  const Volume volume = testing::random_volume(g);
  Slicer slicer(mesh, volume);
  const ImagePlane plane = oblique_plane();
  const PixelMask mask = PixelMask::from_predicate(plane.size[0], plane.size[1], [](std::int64_t i, std::int64_t j) {
    return (i - 48) * (i - 48) + (j - 10) * (j - 10) < 60 * 60;
  });
  SliceOptions options;
  options.threads = v.threads;
  options.element_ids = options.rest_points = v.ids_and_rest_points;
  if (v.field_of_view) options.field_of_view = &mask;
  if (v.slab_samples > 1) {
    options.slab.thickness_mm = 1.0;
    options.slab.samples = v.slab_samples;
  }
  SliceImage image;
  std::vector<std::vector<Vec3>> frames;
  for (int k = 0; k < 12; ++k) frames.push_back(deformed(mesh, 0.1 * k));
  std::int64_t inside = 0;
  for (int k = 0; k < 3; ++k) inside += slicer.slice(plane, frames[k], options, image).pixels_inside;  // warm-up
  const long before = testing::allocations();
  for (int k = 3; k < 12; ++k) inside += slicer.slice(plane, frames[k], options, image).pixels_inside;
  const long per_nine_frames = testing::allocations() - before;
  EXPECT_EQ(per_nine_frames, 0) << v.name;
  EXPECT_GT(inside, 12 * 1000) << "the plane must cut the mesh for the count to mean anything";
}

INSTANTIATE_TEST_SUITE_P(Variants, WarmSlicer,
                         ::testing::Values(Variant{"tets_1_thread", false, 1, false, false, 1},
                                           Variant{"tets_2_threads", false, 2, false, false, 1},
                                           Variant{"tets_ids_rest_points_field", false, 2, true, true, 1},
                                           Variant{"hexahedra_per_pixel", true, 2, true, false, 1},
                                           Variant{"tets_slab", false, 2, true, false, 5}),
                         [](const ::testing::TestParamInfo<Variant>& param) { return std::string(param.param.name); });

}  // namespace
}  // namespace warpslice
