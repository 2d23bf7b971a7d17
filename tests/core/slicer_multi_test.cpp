// One deformed state sampled many ways: thick slabs against separate slices reduced by hand,
// several volumes through one mapping and several planes per frame, each bit-identical to the
// single-volume, single-plane slice, for any thread count.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/slicer.hpp"

namespace warpslice {
namespace {

struct Scene {
  Mesh mesh;
  std::vector<Vec3> x;
  ImagePlane plane;
};

Scene make_scene(bool hexahedra) {
  Scene s{hexahedra ? testing::hex_box_mesh(6, 6, 6, 1.0, Vec3::Zero(), 0.15, 3)
                    : testing::box_mesh(6, 6, 6, 1.0, Vec3::Zero(), 0.2, 3),
          {},
          {}};
  std::mt19937_64 rng(5);
  s.x = testing::smooth_deformation(s.mesh, rng, 0.25, 0.6);
  s.plane = testing::plane_through(Vec3(3.1, 2.9, 3.05), Vec3(1, 0.3, 0.1), Vec3(0, 0.2, 1), 0.06, 110);
  return s;
}

// The rest node nearest to p: pushing it through its neighbours folds the mesh there.
std::size_t nearest_node(const Mesh& mesh, const Vec3& p) {
  std::size_t node = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const double d = (mesh.rest_nodes()[n] - p).norm();
    if (d < best) best = d, node = n;
  }
  return node;
}

// A co-registered volume on another grid: rotated, anisotropic, int16.
Volume oblique_int16_volume() {
  VolumeGeometry g;
  g.size = {14, 12, 13};
  g.spacing = {0.55, 0.6, 0.5};
  g.direction = Eigen::AngleAxisd(0.5, Vec3(1, 1, 0).normalized()).toRotationMatrix();
  g.origin = Vec3(3, 3, 3) - g.direction * g.spacing.asDiagonal() * Vec3(6.5, 5.5, 6);
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<int> u(-1000, 2000);
  std::vector<std::int16_t> v(static_cast<std::size_t>(g.num_voxels()));
  for (auto& value : v) value = static_cast<std::int16_t>(u(rng));
  return Volume(g, std::move(v), "int16 volume");
}

class SlicerMulti : public ::testing::TestWithParam<bool> {};

TEST_P(SlicerMulti, SeveralVolumesThroughOneMappingEqualSeparateSlices) {
  const Scene s = make_scene(GetParam());
  const Volume a = testing::random_volume_over(s.mesh, 9, 1);
  const Volume b = testing::random_volume_over(s.mesh, 9, 2);  // a's grid, other values
  const Volume c = oblique_int16_volume();
  Slicer together(s.mesh, std::vector<const Volume*>{&a, &b, &c});
  for (const auto interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic})
    for (int threads : {1, 2}) {
      SliceOptions options;
      options.interpolation = interp;
      options.threads = threads;
      options.element_ids = options.rest_points = true;
      options.background = -3.5f;
      SliceImage all;
      const SliceStats stats = together.slice(s.plane, s.x, options, all);
      ASSERT_EQ(all.further_intensities.size(), 2u);
      EXPECT_GT(stats.pixels_inside, 1000);
      const Volume* volumes[] = {&a, &b, &c};
      for (int v = 0; v < 3; ++v) {
        Slicer alone(s.mesh, *volumes[v]);
        SliceImage single;
        alone.slice(s.plane, s.x, options, single);
        const std::vector<float>& got = v == 0 ? all.intensity : all.further_intensities[v - 1];
        ASSERT_EQ(got.size(), single.intensity.size());
        for (std::size_t p = 0; p < got.size(); ++p)
          ASSERT_EQ(std::memcmp(&got[p], &single.intensity[p], sizeof(float)), 0)
              << "volume " << v << " pixel " << p << ": " << got[p] << " vs " << single.intensity[p];
        EXPECT_EQ(all.element_ids, single.element_ids);
      }
    }
}

// Slabs against separate slices reduced by hand, for the scene `s` (the samples must cover
// `min_inside` pixels).
void expect_slab_equals_reduction_by_hand(const Scene& s, std::int64_t min_inside);

TEST_P(SlicerMulti, SlabEqualsSeparateSlicesReducedByHand) {
  expect_slab_equals_reduction_by_hand(make_scene(GetParam()), 1000);
}

TEST_P(SlicerMulti, SlabThroughFoldedElementsEqualsSeparateSlicesReducedByHand) {
  Scene s = make_scene(GetParam());
  // Fold the mesh: one interior node pushed through its neighbours, across the plane's slab.
  s.x[nearest_node(s.mesh, Vec3(3, 3, 3))] += Vec3(1.6, -1.2, 1.3);
  const Volume volume = testing::random_volume_over(s.mesh, 4);
  Slicer slicer(s.mesh, volume);
  SliceOptions o;
  SliceImage image;
  ASSERT_GT(slicer.slice(s.plane, s.x, o, image).inverted_elements, 0);
  expect_slab_equals_reduction_by_hand(s, 500);
}

// One volume samples each row in one call over the rest indices its spans wrote; several
// volumes still sample span by span. Through a slot in the mesh (rows whose spans leave gaps),
// folded elements (overlapping spans, where the last span must win) and a field of view, the
// first layer of the second path must equal the image of the first bit for bit.
TEST(SlicerRows, SampledAtOnceEqualSpanBySpanThroughGapsFoldsAndAFieldOfView) {
  const Mesh mesh = testing::box_mesh_if(6, 6, 6, 1.0, Vec3::Zero(), 0.2, 3,
                                         [](int i, int j, int) { return !(i >= 2 && i <= 3 && j >= 2); });
  std::mt19937_64 rng(5);
  std::vector<Vec3> x = testing::smooth_deformation(mesh, rng, 0.25, 0.6);
  x[nearest_node(mesh, Vec3(4.6, 3, 3))] += Vec3(-1.2, 1.2, 1.3);
  const ImagePlane plane = testing::plane_through(Vec3(3.1, 3.4, 3.05), Vec3(1, 0.1, 0.1), Vec3(0, 0.2, 1), 0.06, 110);
  const Volume volume = testing::random_volume_over(mesh, 4);
  Slicer rows(mesh, volume);
  Slicer spans(mesh, std::vector<const Volume*>{&volume, &volume});
  const PixelMask disc = PixelMask::from_predicate(
      110, 110, [](std::int64_t i, std::int64_t j) { return (i - 55) * (i - 55) + (j - 50) * (j - 50) <= 48 * 48; });
  std::int64_t gap_pixels = 0;  // outside the mesh but between two of its spans in a row
  for (const PixelMask* mask : {static_cast<const PixelMask*>(nullptr), &disc})
    for (const Interpolation interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic})
      for (const int threads : {1, 2}) {
        SliceOptions o;
        o.interpolation = interp;
        o.threads = threads;
        o.element_ids = true;
        o.background = -3.0f;
        o.field_of_view = mask;
        o.outside_field_value = 17.0f;
        SliceImage one, two;
        ASSERT_GT(rows.slice(plane, x, o, one).inverted_elements, 0);
        spans.slice(plane, x, o, two);
        EXPECT_EQ(one.intensity, two.intensity) << interpolation_name(interp) << (mask ? " with a field of view" : "");
        EXPECT_EQ(one.element_ids, two.element_ids);
        EXPECT_EQ(rows.stats().pixels_inside, spans.stats().pixels_inside);
        EXPECT_GT(rows.stats().pixels_inside, 3000);
        gap_pixels = 0;
        for (std::int64_t j = 0; j < 110; ++j) {
          std::int64_t first = 110, last = -1;
          for (std::int64_t i = 0; i < 110; ++i)
            if (one.element_ids[j * 110 + i] >= 0) first = std::min(first, i), last = std::max(last, i);
          for (std::int64_t i = first; i < last; ++i) gap_pixels += one.element_ids[j * 110 + i] == kOutsideMesh;
        }
        EXPECT_GT(gap_pixels, 500) << "the slot must leave gaps inside rows";
      }
}

void expect_slab_equals_reduction_by_hand(const Scene& s, std::int64_t min_inside) {
  const Volume volume = testing::random_volume_over(s.mesh, 10, 4);
  Slicer slicer(s.mesh, volume);
  const Vec3 normal = s.plane.normal();
  for (const SlabMode mode : {SlabMode::Mean, SlabMode::Max, SlabMode::Min})
    for (const int samples : {2, 5}) {
      SliceOptions options;
      options.element_ids = options.rest_points = true;
      options.background = -9.0f;
      options.slab.thickness_mm = 1.2;
      options.slab.samples = samples;
      options.slab.mode = mode;
      if (samples == 5) options.slab.weights = {0.1, 0.6, 1.0, 0.6, 0.0};
      // The samples one by one.
      std::vector<SliceImage> one(samples);
      SliceOptions plain = options;
      plain.slab = {};
      for (int k = 0; k < samples; ++k) {
        ImagePlane p = s.plane;
        p.origin += (1.2 * (double(k) / (samples - 1) - 0.5)) * normal;
        slicer.slice(p, s.x, plain, one[k]);
      }
      for (int threads : {1, 2}) {
        options.threads = threads;
        SliceImage slab;
        const SliceStats stats = slicer.slice(s.plane, s.x, options, slab);
        std::int64_t inside = 0;
        for (std::size_t p = 0; p < slab.intensity.size(); ++p) {
          bool all_inside = true;
          double sum = 0, weights = 0;
          float extreme = 0;
          bool first = true;
          for (int k = 0; k < samples; ++k) {
            all_inside = all_inside && one[k].element_ids[p] >= 0;
            const double w = options.slab.weights.empty() ? 1.0 : options.slab.weights[k];
            sum += w * one[k].intensity[p];
            weights += w;
            if (mode != SlabMode::Mean && w > 0) {
              const float v = one[k].intensity[p];
              extreme = first ? v : mode == SlabMode::Max ? std::max(extreme, v) : std::min(extreme, v);
              first = false;
            }
          }
          if (!all_inside) {
            EXPECT_LT(slab.element_ids[p], 0);
            EXPECT_EQ(slab.intensity[p], -9.0f);
            EXPECT_TRUE(std::isnan(slab.rest_points[3 * p]));
            continue;
          }
          ++inside;
          EXPECT_EQ(slab.element_ids[p], one[samples / 2].element_ids[p]);
          EXPECT_EQ(slab.rest_points[3 * p + 1], one[samples / 2].rest_points[3 * p + 1]);
          const float expected = mode == SlabMode::Mean ? static_cast<float>(sum / weights) : extreme;
          ASSERT_EQ(slab.intensity[p], expected) << slab_mode_name(mode) << " pixel " << p;
        }
        EXPECT_EQ(stats.pixels_inside, inside);
        EXPECT_GT(inside, min_inside);
      }
    }
}

TEST_P(SlicerMulti, SlabsThroughSeveralVolumesAndAFieldOfViewEqualSingleVolumeSlabs) {
  const Scene s = make_scene(GetParam());
  const Volume a = testing::random_volume_over(s.mesh, 9, 1);
  const Volume c = oblique_int16_volume();
  Slicer together(s.mesh, std::vector<const Volume*>{&a, &c});
  Slicer alone_a(s.mesh, a), alone_c(s.mesh, c);
  const PixelMask disc = PixelMask::from_predicate(
      110, 110, [](std::int64_t i, std::int64_t j) { return (i - 55) * (i - 55) + (j - 50) * (j - 50) <= 45 * 45; });
  for (const SlabMode mode : {SlabMode::Mean, SlabMode::Max, SlabMode::Min}) {
    SliceOptions options;
    options.element_ids = options.rest_points = true;
    options.field_of_view = &disc;
    options.outside_field_value = 42.0f;
    options.slab.thickness_mm = 0.9;
    options.slab.samples = 4;
    options.slab.mode = mode;
    options.slab.weights = {0.5, 1.0, 1.0, 0.0};
    SliceImage both, single_a, single_c;
    together.slice(s.plane, s.x, options, both);
    alone_a.slice(s.plane, s.x, options, single_a);
    alone_c.slice(s.plane, s.x, options, single_c);
    EXPECT_EQ(both.intensity, single_a.intensity) << slab_mode_name(mode);
    ASSERT_EQ(both.further_intensities.size(), 1u);
    EXPECT_EQ(both.further_intensities[0], single_c.intensity) << slab_mode_name(mode);
    EXPECT_EQ(both.element_ids, single_a.element_ids);
    std::int64_t outside = 0;
    for (std::int64_t j = 0; j < 110; ++j)
      for (std::int64_t i = 0; i < 110; ++i)
        if (!disc.contains(i, j)) {
          ++outside;
          EXPECT_EQ(both.element_ids[j * 110 + i], kOutsideFieldOfView);
          EXPECT_EQ(both.intensity[j * 110 + i], 42.0f);
          EXPECT_EQ(both.further_intensities[0][j * 110 + i], 42.0f);
        }
    EXPECT_GT(outside, 0);
  }
}

TEST_P(SlicerMulti, SeveralPlanesPerFrameEqualSinglePlanes) {
  const Scene s = make_scene(GetParam());
  const Volume volume = testing::random_volume_over(s.mesh, 9, 6);
  Slicer slicer(s.mesh, volume);
  // A biplane probe: two orthogonal planes through one axis, and a third MPR view.
  const ImagePlane planes[] = {
      s.plane, testing::plane_through(Vec3(3.1, 2.9, 3.05), Vec3(0, 0.2, 1), Vec3(-0.3, 1, 0.1), 0.07, 90),
      testing::plane_through(Vec3(2.5, 3.5, 2.8), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.05, 100)};
  const PixelMask corner =
      PixelMask::from_predicate(90, 90, [](std::int64_t i, std::int64_t j) { return i + j < 100; });
  const PixelMask* masks[] = {nullptr, &corner, nullptr};
  SliceOptions options;
  options.element_ids = true;
  std::vector<SliceImage> images(3);
  const auto stats = slicer.slice_planes(planes, s.x, options, images, masks);
  ASSERT_EQ(stats.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    SliceOptions o = options;
    o.field_of_view = masks[k];
    SliceImage single;
    const SliceStats alone = slicer.slice(planes[k], s.x, o, single);
    EXPECT_EQ(images[k].intensity, single.intensity) << "plane " << k;
    EXPECT_EQ(images[k].element_ids, single.element_ids) << "plane " << k;
    EXPECT_EQ(stats[k].pixels_inside, alone.pixels_inside);
  }
  std::vector<SliceImage> too_few(2);
  EXPECT_THROW(slicer.slice_planes(planes, s.x, options, too_few), InputError);
}

INSTANTIATE_TEST_SUITE_P(ElementTypes, SlicerMulti, ::testing::Values(false, true),
                         [](const auto& param_info) { return param_info.param ? "Hexahedra" : "Tets"; });

TEST(Slab, BadSlabsAreRefused) {
  Slab s;
  s.thickness_mm = 2.0;
  EXPECT_THROW(s.validate(), InputError);  // thick but one sample
  s.samples = 3;
  s.weights = {1, 1};
  EXPECT_THROW(s.validate(), InputError);
  s.weights = {0, 0, 0};
  EXPECT_THROW(s.validate(), InputError);
  s.weights = {1, std::nan(""), 1};
  EXPECT_THROW(s.validate(), InputError);
  s.weights = {};
  s.thickness_mm = -1;
  EXPECT_THROW(s.validate(), InputError);
  s.thickness_mm = 2;
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(s.offset(0), -1.0);
  EXPECT_EQ(s.offset(1), 0.0);
  EXPECT_EQ(s.offset(2), 1.0);
}

}  // namespace
}  // namespace warpslice
