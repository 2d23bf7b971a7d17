#include "warpslice/modalities/display_chain.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

TEST(DisplayChain, TgcGainLogCompressionAndGreyMapFollowTheirClosedForms) {
  const TimeGainCompensation tgc{{{10.0, 0.0}, {50.0, 20.0}}};
  EXPECT_EQ(tgc.gain_db(0.0), 0.0);
  EXPECT_DOUBLE_EQ(tgc.gain_db(30.0), 10.0);
  EXPECT_EQ(tgc.gain_db(80.0), 20.0);
  const GreyMap curve{{{0.0, 0.0}, {0.5, 200.0}, {1.0, 255.0}}};
  const DisplayChain chain({tgc, OverallGain{6.0}, LogCompression{60.0}, curve});
  for (double envelope : {1e-4, 0.01, 0.3, 1.0, 4.0})
    for (double depth : {0.0, 22.0, 49.0, 70.0}) {
      const double db = 20.0 * std::log10(envelope) + 6.0 + tgc.gain_db(depth);
      const double level = std::clamp((db + 60.0) / 60.0, 0.0, 1.0);
      EXPECT_NEAR(chain.level(envelope, depth), level, 1e-12);
      const double grey = level < 0.5 ? 400.0 * level : 200.0 + 110.0 * (level - 0.5);
      EXPECT_EQ(chain.grey(envelope, depth), static_cast<std::uint8_t>(std::lround(grey)));
    }
  EXPECT_EQ(chain.grey(0.0, 0.0), 0);           // no echo: black
  EXPECT_EQ(chain.grey(std::nan(""), 0.0), 0);  // nor a NaN, through a curved map too
  const DisplayChain decompressed({LogDecompression{50.0}, LogCompression{50.0}, curve});
  EXPECT_EQ(decompressed.grey(std::nan(""), 0.0), 0);
}

TEST(DisplayChain, DecompressionUndoesAnEightBitLogCompression) {
  const DisplayChain chain({LogDecompression{50.0}, LogCompression{50.0}});
  for (int g = 0; g < 256; ++g) EXPECT_EQ(chain.grey(g, 0.0), g);
  // 3 dB of gain on a 60 dB display moves a grey by 12.75 levels.
  const DisplayChain brighter({LogDecompression{60.0}, OverallGain{3.0}, LogCompression{60.0}});
  EXPECT_EQ(brighter.grey(100.0, 0.0), 113);
}

TEST(DisplayChain, ImagesAreThePixelFormulaInsideAndTheBackgroundOutside) {
  const PixelMask fov = PixelMask::from_predicate(7, 5, [](std::int64_t i, std::int64_t j) { return i >= j; });
  std::vector<float> values(35), depth(35);
  for (int p = 0; p < 35; ++p) values[p] = 0.05f * float(p), depth[p] = 2.0f * float(p);
  const DisplayChain chain({TimeGainCompensation{{{0.0, 0.0}, {70.0, 30.0}}}, LogCompression{40.0}}, 17);
  std::vector<std::uint8_t> out(35);
  for (int threads : {1, 2}) {
    chain.apply(values, depth, fov, out, threads);
    for (int p = 0; p < 35; ++p)
      EXPECT_EQ(out[p], fov.contains(p % 7, p / 7) ? chain.grey(values[p], depth[p]) : 17) << p;
  }
  std::vector<std::uint8_t> short_out(3);
  EXPECT_THROW(chain.apply(values, depth, fov, short_out), InputError);
}

TEST(DisplayChain, RejectsStepsOutOfOrderOrOutOfRange) {
  EXPECT_THROW(DisplayChain({OverallGain{3.0}}), InputError);                            // no log
  EXPECT_THROW(DisplayChain({LogCompression{60.0}, OverallGain{3.0}}), InputError);      // gain after log
  EXPECT_THROW(DisplayChain({LogCompression{60.0}, LogCompression{50.0}}), InputError);  // two logs
  EXPECT_THROW(DisplayChain({LogCompression{60.0}, GreyMap{}, GreyMap{}}), InputError);  // map not last
  EXPECT_THROW(DisplayChain({OverallGain{1.0}, LogDecompression{50.0}, LogCompression{60.0}}), InputError);
  EXPECT_THROW(DisplayChain({LogCompression{-1.0}}), InputError);
  EXPECT_THROW(DisplayChain({LogCompression{60.0}, GreyMap{{{0.5, 10.0}, {0.2, 20.0}}}}), InputError);
  EXPECT_THROW(DisplayChain({TimeGainCompensation{{{0.0, NAN}}}, LogCompression{60.0}}), InputError);
  try {
    DisplayChain({LogCompression{60.0}, OverallGain{3.0}}, 0, "scene.json: display");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.json: display: step 1 (\"gain\")"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace warpslice
