#include "warpslice/modalities/speckle_volume.hpp"

#include <gtest/gtest.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

SpeckleVolumeOptions small_options() {
  SpeckleVolumeOptions o;
  o.geometry.size = {40, 20, 40};
  o.geometry.spacing = {0.25, 0.5, 0.25};
  // Left half hypoechoic.
  o.echogenicity = [](const Vec3& x) { return x.x() < 5.0 ? 0.2 : 1.0; };
  return o;
}

double mean_over(const Volume& v, std::int64_t i0, std::int64_t i1) {
  double sum = 0;
  std::int64_t n = 0;
  for (std::int64_t k = 5; k < 35; ++k)
    for (std::int64_t j = 2; j < 18; ++j)
      for (std::int64_t i = i0; i < i1; ++i, ++n) sum += v.value(i, j, k);
  return sum / double(n);
}

TEST(SpeckleVolume, EchogenicityShowsAsBrightnessAndTheSeedFixesTheResult) {
  const auto options = small_options();
  const Volume a = make_speckle_volume(options);
  const Volume b = make_speckle_volume(options);
  EXPECT_EQ(a.type(), VoxelType::UInt8);
  EXPECT_EQ(std::get<0>(a.voxels()), std::get<0>(b.voxels()));
  // 0.2 amplitude is -14 dB: about 73 grey levels darker on a 50 dB scale.
  const double dark = mean_over(a, 2, 16), bright = mean_over(a, 24, 38);
  EXPECT_NEAR(bright - dark, 255.0 * 14.0 / 50.0, 15.0);
  auto other = options;
  other.seed = 99;
  EXPECT_NE(std::get<0>(make_speckle_volume(other).voxels()), std::get<0>(a.voxels()));
}

TEST(SpeckleVolume, RejectsBadOptions) {
  auto o = small_options();
  o.psf_sigma = {0.1, -1, 0.1};
  EXPECT_THROW(make_speckle_volume(o), InputError);
  o = small_options();
  o.geometry.size = {0, 4, 4};
  EXPECT_THROW(make_speckle_volume(o), InputError);
}

}  // namespace
}  // namespace warpslice
