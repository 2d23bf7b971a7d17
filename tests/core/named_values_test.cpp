// The name tables beside the enums users name: every value has one name and back, the names are
// the documented spellings, and a name not in a table is refused.
#include "warpslice/core/named_values.hpp"

#include <gtest/gtest.h>

#include "warpslice/core/sampling.hpp"
#include "warpslice/core/slicer.hpp"

namespace warpslice {
namespace {

TEST(NamedValues, InterpolationsAndSlabModesRoundTripThroughTheirNames) {
  for (const auto& entry : kInterpolationNames) {
    EXPECT_EQ(value_named(kInterpolationNames, interpolation_name(entry.value)), entry.value);
    EXPECT_STREQ(interpolation_name(entry.value), entry.name);
  }
  for (const auto& entry : kSlabModeNames)
    EXPECT_EQ(value_named(kSlabModeNames, slab_mode_name(entry.value)), entry.value);
  EXPECT_EQ(names_of(kInterpolationNames), (std::vector<std::string>{"nearest", "linear", "cubic"}));
  EXPECT_EQ(name_list(kInterpolationNames), "nearest, linear or cubic");
  EXPECT_EQ(name_list(kSlabModeNames), "mean, max or min");
  EXPECT_STREQ(slab_mode_name(SlabMode::Max), "max");
  static_assert(value_named(kInterpolationNames, "cubic") == Interpolation::Cubic);  // usable at compile time
  EXPECT_FALSE(value_named(kInterpolationNames, "bicubic").has_value());
  EXPECT_FALSE(value_named(kSlabModeNames, "Max").has_value());  // the documented spelling only
}

}  // namespace
}  // namespace warpslice
