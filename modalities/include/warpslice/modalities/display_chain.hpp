#pragma once
// A scanner's display chain: the steps from echo envelope to an 8-bit B-mode grey, each a small
// value applied in order to the pixels inside the field of view. Gains act on the envelope
// (amplitude: +6 dB doubles it), log compression maps a dynamic range of it onto display levels
// 0..1, and a grey map turns levels into 0..255. Pixels outside the field of view get the
// chain's background.
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "warpslice/core/pixel_mask.hpp"
#include "warpslice/core/types.hpp"

namespace warpslice {

/// Undoes an 8-bit log compression, for reference volumes that are B-mode already (acquired, or
/// from make_speckle_volume): grey g in 0..255 becomes the envelope 10^((g / 255 - 1) * DR / 20).
/// Only as the chain's first step.
struct LogDecompression {
  double dynamic_range_db = 50.0;
};

/// Time-gain compensation: a gain (dB) against depth along the beam (mm), piecewise linear
/// through `depth_gain_db` (sorted by depth), constant before the first point and after the last.
struct TimeGainCompensation {
  std::vector<Vec2> depth_gain_db;
  double gain_db(double depth_mm) const;
};

struct OverallGain {
  double gain_db = 0.0;
};

/// Envelope to display level: envelope 1 (0 dB) is level 1, -dynamic_range_db is level 0, clamped.
struct LogCompression {
  double dynamic_range_db = 60.0;
};

/// Display level to grey: piecewise linear through `level_grey` (levels 0..1 ascending, greys
/// 0..255), the straight line by default; rounded to the nearest grey.
struct GreyMap {
  std::vector<Vec2> level_grey{{0.0, 0.0}, {1.0, 255.0}};
  double grey(double level) const;
};

using DisplayStep = std::variant<LogDecompression, TimeGainCompensation, OverallGain, LogCompression, GreyMap>;

/// "decompress", "tgc", "gain", "log" or "grey_map".
const char* display_step_name(const DisplayStep& step);

class DisplayChain {
 public:
  /// Validates (InputError naming `source`): at most one LogDecompression, first; gains before
  /// the one LogCompression; at most one GreyMap, after it, and last (a straight-line map is
  /// implied when there is none); every number finite, dynamic ranges positive, TGC depths
  /// ascending and curve levels ascending within 0..1 and greys within 0..255.
  DisplayChain(std::vector<DisplayStep> steps, std::uint8_t background = 0,
               const std::string& source = "display chain");
  /// Gain 0 dB, 60 dB dynamic range, straight grey map, black background.
  DisplayChain();

  std::span<const DisplayStep> steps() const { return m_steps; }
  std::uint8_t background() const { return m_background; }
  /// The chain's display level (0..1) of one pixel: `value` (an envelope, or a grey with a
  /// LogDecompression first) at `depth_mm` along its beam.
  double level(double value, double depth_mm) const;
  /// The grey of that level.
  std::uint8_t grey(double value, double depth_mm) const;

  /// The summed gains (overall and TGC) at each depth (dB): what apply_with_gains() takes, so
  /// that a fixed probe computes them once rather than every frame.
  std::vector<float> gain_map(std::span<const float> depth_mm) const;

  /// Every pixel of a width x height image (row-major): inside `field_of_view` the grey of
  /// values[p] at depth_mm[p], outside the background. The same result as grey() per pixel,
  /// for any thread count (0: all hardware threads).
  void apply(std::span<const float> values, std::span<const float> depth_mm, const PixelMask& field_of_view,
             std::span<std::uint8_t> out, int threads = 0) const;
  /// The same with the gains given per pixel (from gain_map()).
  void apply_with_gains(std::span<const float> values, std::span<const float> gain_db, const PixelMask& field_of_view,
                        std::span<std::uint8_t> out, int threads = 0) const;

 private:
  std::vector<DisplayStep> m_steps;
  std::uint8_t m_background = 0;
  // The steps folded into one formula: level = (input_db + gain_db(depth) + range) / range, with
  // input_db = 20 log10(envelope) or, after a decompression, (g / 255 - 1) * its range.
  double m_decompress_range_db = 0.0;  // 0: the input is an envelope
  double m_gain_db = 0.0;              // overall gains, summed
  std::vector<TimeGainCompensation> m_tgc;
  double m_range_db = 60.0;
  GreyMap m_grey_map;
  bool m_straight_grey_map = true;  // level * 255: no search per pixel
  void fold();
  double gains_db(double depth_mm) const;
  std::uint8_t grey_at(double value, double gain_db) const;
};

}  // namespace warpslice
