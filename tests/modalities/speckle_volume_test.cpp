#include "warpslice/modalities/speckle_volume.hpp"

#include <algorithm>
#include <cmath>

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

TEST(SpeckleVolume, TheEnvelopeIsFloatWithMedianOneAndTheUint8VolumeIsItThroughTheDisplayChain) {
  const auto options = small_options();
  const Volume envelope = make_speckle_envelope(options);
  ASSERT_EQ(envelope.type(), VoxelType::Float32);
  std::vector<float> e = std::get<std::vector<float>>(envelope.voxels());
  const Volume grey = make_speckle_volume(options);
  const DisplayChain chain = speckle_volume_display();
  for (std::size_t n = 0; n < e.size(); n += 97) EXPECT_EQ(std::get<0>(grey.voxels())[n], chain.grey(e[n], 0.0));
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  EXPECT_NEAR(e[e.size() / 2], 1.0, 0.02);
  // Sparse scatterers: the same mean power, more spread (higher contrast speckle).
  auto sparse = options;
  sparse.echogenicity = [](const Vec3&) { return 1.0; };
  sparse.scatterer_density = [](const Vec3&) { return 0.05; };
  auto dense = sparse;
  dense.scatterer_density = [](const Vec3&) { return 1.0; };
  const auto contrast = [](const Volume& v) {
    double sum = 0, sum2 = 0;
    const auto& x = std::get<std::vector<float>>(v.voxels());
    for (float f : x) sum += double(f) * f, sum2 += double(f) * f * f * f;
    const double mean = sum / double(x.size());
    return std::sqrt(sum2 / double(x.size()) - mean * mean) / mean;  // of the intensity
  };
  EXPECT_GT(contrast(make_speckle_envelope(sparse)), 1.1 * contrast(make_speckle_envelope(dense)));
  sparse.scatterer_density = [](const Vec3&) { return 1.5; };
  EXPECT_THROW(make_speckle_envelope(sparse), InputError);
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
