#include "warpslice/core/volume.hpp"

#include <memory>
#include <optional>
#include <stdexcept>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "warpslice/core/error.hpp"
#include "warpslice/core/sampling.hpp"

namespace warpslice {
namespace {

Volume linear_ramp_volume() {
  VolumeGeometry g;
  g.size = {4, 5, 6};
  std::vector<float> v;
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 4; ++i) v.push_back(static_cast<float>(1 + 2 * i + 3 * j + 5 * k));
  return Volume(g, v);
}

TEST(Sampling, TrilinearReproducesLinearFunctionsUpToTheLastVoxel) {
  const Volume volume = linear_ramp_volume();
  with_sampler(volume, Interpolation::Linear, -1.0f, [](auto sample) {
    for (double x : {0.0, 0.25, 1.5, 3.0})
      for (double y : {0.0, 2.7, 4.0})
        for (double z : {0.0, 4.5, 5.0}) EXPECT_NEAR(sample(x, y, z), 1 + 2 * x + 3 * y + 5 * z, 1e-4);
  });
}

TEST(Sampling, OutsideTheVoxelCentresIsBackgroundForBothInterpolations) {
  const Volume volume = linear_ramp_volume();
  for (auto interp : {Interpolation::Nearest, Interpolation::Linear})
    with_sampler(volume, interp, -7.0f, [](auto sample) {
      EXPECT_EQ(sample(-1e-9, 1, 1), -7.0f);
      EXPECT_EQ(sample(3.0000001, 1, 1), -7.0f);
      EXPECT_EQ(sample(1, 1, 5.5), -7.0f);
      EXPECT_EQ(sample(std::numeric_limits<double>::quiet_NaN(), 1, 1), -7.0f);
      EXPECT_NE(sample(3.0, 4.0, 5.0), -7.0f);
    });
}

TEST(Sampling, NearestRoundsHalvesUp) {
  const Volume volume = linear_ramp_volume();
  with_sampler(volume, Interpolation::Nearest, 0.0f, [](auto sample) {
    EXPECT_EQ(sample(0.49, 0, 0), 1.0f);
    EXPECT_EQ(sample(0.5, 0, 0), 3.0f);
    EXPECT_EQ(sample(2.6, 1.2, 0), 1 + 2 * 3 + 3 * 1);
  });
}

TEST(Volume, SingleVoxelAxesSampleTheirOnlyLayer) {
  VolumeGeometry g;
  g.size = {3, 1, 1};
  const Volume volume(g, std::vector<std::uint8_t>{10, 20, 30});
  with_sampler(volume, Interpolation::Linear, 0.0f, [](auto sample) {
    EXPECT_NEAR(sample(1.5, 0, 0), 25.0f, 1e-5);
    EXPECT_EQ(sample(1.5, 0.1, 0), 0.0f);
  });
}

TEST(Volume, RejectsWrongVoxelCountAndBadGeometry) {
  VolumeGeometry g;
  g.size = {2, 2, 2};
  EXPECT_THROW(Volume(g, std::vector<float>(7)), InputError);
  g.spacing = {1, 0, 1};
  EXPECT_THROW(Volume(g, std::vector<float>(8)), InputError);
  g.spacing = {1, 1, 1};
  g.direction.col(2) = g.direction.col(1);
  EXPECT_THROW(Volume(g, std::vector<float>(8)), InputError);
}

TEST(Volume, WorldAndIndexFramesAreInverse) {
  VolumeGeometry g;
  g.size = {2, 2, 2};
  g.spacing = {0.5, 2.0, 1.5};
  g.origin = {10, -3, 7};
  g.direction = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 idx(0.3, 1.7, -2.0);
  EXPECT_LT((g.index_from_world(g.world_from_index(idx)) - idx).norm(), 1e-12);
  EXPECT_LT((g.world_from_index(Vec3(1, 0, 0)) - g.origin - 0.5 * g.direction.col(0)).norm(), 1e-12);
}

TEST(Volume, NearestValueIsTheNearestVoxelClampedToTheGrid) {
  Volume ramp = linear_ramp_volume();
  VolumeGeometry g = ramp.geometry();
  g.spacing = {0.5, 2.0, 1.0};
  g.origin = {10, -3, 7};
  const Volume volume(g, ramp.voxels());
  // Voxel (2, 1, 3) lies at (11, -1, 10); a point 0.2 voxel away from it is its value.
  EXPECT_EQ(volume.nearest_value(Vec3(11.1, -1.4, 9.8)), volume.value(2, 1, 3));
  // Far outside, the nearest voxel on the border (a label volume's edge, not a made-up value).
  EXPECT_EQ(volume.nearest_value(Vec3(-100, -100, -100)), volume.value(0, 0, 0));
  EXPECT_EQ(volume.nearest_value(Vec3(100, 100, 100)), volume.value(3, 4, 5));
  EXPECT_EQ(volume.nearest_value(Vec3(11.0, 100, 7.4)), volume.value(2, 4, 0));
}

TEST(Volume, BorrowedVoxelsSampleAsOwnedOnesAndStayAliveWithTheVolume) {
  const Volume owned = linear_ramp_volume();
  auto memory = std::make_shared<std::vector<float>>(std::get<std::vector<float>>(owned.voxels()));
  std::weak_ptr<std::vector<float>> watch = memory;
  std::optional<Volume> borrowed;
  borrowed.emplace(owned.geometry(), VoxelSpan(std::span<const float>(*memory)), memory);
  memory.reset();
  EXPECT_FALSE(watch.expired());  // the volume keeps its owner
  EXPECT_TRUE(borrowed->borrows_voxels());
  EXPECT_EQ(borrowed->type(), VoxelType::Float32);
  EXPECT_EQ(std::get<std::span<const float>>(borrowed->voxel_data()).data(), watch.lock()->data());  // no copy
  EXPECT_THROW(static_cast<void>(borrowed->voxels()), std::logic_error);
  EXPECT_EQ(borrowed->value(2, 3, 4), owned.value(2, 3, 4));
  EXPECT_EQ(borrowed->value_range(), owned.value_range());
  with_sampler(owned, Interpolation::Linear, 0.0f, [&](auto a) {
    with_sampler(*borrowed, Interpolation::Linear, 0.0f, [&](auto b) {
      for (double x : {0.0, 1.3, 2.9}) EXPECT_EQ(a(x, 1.7, 3.2), b(x, 1.7, 3.2));
    });
  });
  const Volume copy = *borrowed;  // copies share the borrowed voxels
  borrowed.reset();
  EXPECT_FALSE(watch.expired());
  EXPECT_EQ(copy.value(1, 1, 1), owned.value(1, 1, 1));
  // The count is checked as for owned voxels; an owner is required.
  const std::vector<float> few(7);
  EXPECT_THROW(Volume(owned.geometry(), VoxelSpan(std::span<const float>(few)), std::make_shared<int>(0)), InputError);
  EXPECT_THROW(Volume(owned.geometry(), VoxelSpan(std::span<const float>(few)), nullptr), std::logic_error);
}

}  // namespace
}  // namespace warpslice
