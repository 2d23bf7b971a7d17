#include "warpslice/modalities/window_level.hpp"

#include <gtest/gtest.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

TEST(WindowLevel, CtPresetsAreOhifs) {
  const WindowLevel brain = ct_window_preset("ct-brain");
  EXPECT_EQ(brain.window, 80.0);
  EXPECT_EQ(brain.level, 40.0);
  EXPECT_EQ(brain.display().low, 0.0f);
  EXPECT_EQ(brain.display().high, 80.0f);
  const WindowLevel lung = ct_window_preset("ct-lung");
  EXPECT_EQ(lung.display().low, -1350.0f);
  EXPECT_EQ(lung.display().high, 150.0f);
  EXPECT_EQ(ct_window_preset("ct-bone").level, 480.0);
  EXPECT_EQ(ct_window_preset("ct-soft-tissue").window, 400.0);
  EXPECT_EQ(ct_window_preset_names().size(), 4u);
  EXPECT_THROW(ct_window_preset("ct-liver"), InputError);
  EXPECT_THROW((WindowLevel{0.0, 10.0}.validate("w")), InputError);
}

TEST(WindowLevel, PercentileWindowSpansTheChosenRanks) {
  VolumeGeometry g;
  g.size = {10, 10, 10};
  std::vector<std::int16_t> v(1000);
  for (int k = 0; k < 1000; ++k) v[k] = static_cast<std::int16_t>((k * 37) % 1000);  // 0..999, shuffled
  const Volume volume(g, std::move(v));
  const WindowLevel w = percentile_window(volume, 1.0, 99.0);
  // Nearest ranks of 0.01 * 999 and 0.99 * 999: values 10 and 989.
  EXPECT_EQ(w.display().low, 10.0f);
  EXPECT_EQ(w.display().high, 989.0f);
  const WindowLevel all = percentile_window(volume, 0.0, 100.0);
  EXPECT_EQ(all.display().low, 0.0f);
  EXPECT_EQ(all.display().high, 999.0f);
  EXPECT_THROW(percentile_window(volume, 50.0, 40.0), InputError);
}

}  // namespace
}  // namespace warpslice
