#include "warpslice/modalities/display_chain.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/parallel.hpp"

#include "overloaded.hpp"

namespace warpslice {
namespace {

// Piecewise linear through `points` (x ascending), constant beyond the ends.
double piecewise_linear(std::span<const Vec2> points, double x) {
  if (points.empty()) return 0.0;
  if (!(x > points.front().x())) return points.front().y();  // NaN too
  if (x >= points.back().x()) return points.back().y();
  const auto upper =
      std::upper_bound(points.begin(), points.end(), x, [](double v, const Vec2& p) { return v < p.x(); });
  const Vec2& b = *upper;
  const Vec2& a = *(upper - 1);
  if (b.x() == a.x()) return b.y();
  return a.y() + (x - a.x()) * (b.y() - a.y()) / (b.x() - a.x());
}

// log2 to about 1e-12 (the atanh series on a mantissa in [sqrt(1/2), sqrt(2))), a few times
// faster than std::log10 and exact enough for 8-bit output: 20 log10 x = 6.02 log2 x dB.
double fast_log2(double x) {
  if (!(x >= std::numeric_limits<double>::min())) return -std::numeric_limits<double>::infinity();
  if (x == std::numeric_limits<double>::infinity()) return x;
  const auto bits = std::bit_cast<std::uint64_t>(x);
  auto exponent = static_cast<std::int64_t>((bits >> 52) & 0x7ff) - 1023;
  double m = std::bit_cast<double>((bits & 0x000f'ffff'ffff'ffffull) | 0x3ff0'0000'0000'0000ull);  // [1, 2)
  if (m > std::numbers::sqrt2) m *= 0.5, ++exponent;
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
  const double series =
      1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 + s2 / 13)))));
  return static_cast<double>(exponent) + 2.0 * s * series / std::numbers::ln2;
}

constexpr double kDbPerLog2 = 20.0 * 0.30102999566398119521;  // 20 log10(2)

// 20 log10(x) in float, branch-free so that loops over pixels vectorize: the atanh series on the
// mantissa in [1, 2) (error below 1e-6 dB, a ten-thousandth of a grey level on a 60 dB display).
// Zero, negative and denormal envelopes are clamped to 1e-30 (-600 dB: black on any display).
inline float fast_db(float x) {
  x = x > 1e-30f ? x : 1e-30f;
  const auto bits = std::bit_cast<std::int32_t>(x);
  const auto exponent = static_cast<float>((bits >> 23) - 127);
  const float m = std::bit_cast<float>((bits & 0x007fffff) | 0x3f800000);
  const float s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
  const float ln_m =
      2.0f * s * (1.0f + s2 * (1.0f / 3 + s2 * (1.0f / 5 + s2 * (1.0f / 7 + s2 * (1.0f / 9 + s2 / 11)))));
  return static_cast<float>(kDbPerLog2) * (exponent + ln_m * static_cast<float>(1.0 / std::numbers::ln2));
}

// One pixel of a straight-map chain; the same arithmetic in grey() and apply(): the level from
// the signal in dB, clamped to [0, 1], times 255, rounded.
inline std::uint8_t straight_grey_db(float db, float gain_db, float range_db) {
  float level = (db + gain_db + range_db) / range_db;
  level = level > 0.0f ? level : 0.0f;
  level = level < 1.0f ? level : 1.0f;
  return static_cast<std::uint8_t>(static_cast<std::int32_t>(level * 255.0f + 0.5f));
}
inline float decompressed_db(float grey, float decompress_db) { return (grey * (1.0f / 255) - 1.0f) * decompress_db; }

// Spans of pixels, written as plain loops over restrict pointers so that they vectorize.
void grey_span_log(const float* __restrict v, const float* __restrict g, std::uint8_t* __restrict out, std::int64_t n,
                   float range_db) {
  for (std::int64_t i = 0; i < n; ++i) out[i] = straight_grey_db(fast_db(v[i]), g[i], range_db);
}
void grey_span_decompressed(const float* __restrict v, const float* __restrict g, std::uint8_t* __restrict out,
                            std::int64_t n, float decompress_db, float range_db) {
  for (std::int64_t i = 0; i < n; ++i) out[i] = straight_grey_db(decompressed_db(v[i], decompress_db), g[i], range_db);
}

void require(bool ok, const std::string& source, const std::string& what) {
  if (!ok) throw InputError(fmt::format("{}: {}", source, what));
}

void check_points(std::span<const Vec2> points, const std::string& source, const char* step, double x_lo, double x_hi,
                  double y_lo, double y_hi) {
  require(!points.empty(), source, fmt::format("{}: needs at least one point", step));
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Vec2& p = points[k];
    require(std::isfinite(p.x()) && std::isfinite(p.y()), source, fmt::format("{}: point {} is not finite", step, k));
    require(p.x() >= x_lo && p.x() <= x_hi && p.y() >= y_lo && p.y() <= y_hi, source,
            fmt::format("{}: point {} ({}, {}) is outside [{}, {}] x [{}, {}]", step, k, p.x(), p.y(), x_lo, x_hi, y_lo,
                        y_hi));
    require(k == 0 || p.x() >= points[k - 1].x(), source,
            fmt::format("{}: points must be sorted, point {} is not", step, k));
  }
}

}  // namespace

double TimeGainCompensation::gain_db(double depth_mm) const { return piecewise_linear(depth_gain_db, depth_mm); }

double GreyMap::grey(double level) const { return piecewise_linear(level_grey, level); }

const char* display_step_name(const DisplayStep& step) {
  return std::visit(
      Overloaded{[](const LogDecompression&) { return "decompress"; },
                 [](const TimeGainCompensation&) { return "tgc"; }, [](const OverallGain&) { return "gain"; },
                 [](const LogCompression&) { return "log"; }, [](const GreyMap&) { return "grey_map"; }},
      step);
}

DisplayChain::DisplayChain() : DisplayChain({OverallGain{0.0}, LogCompression{60.0}, GreyMap{}}) {}

DisplayChain::DisplayChain(std::vector<DisplayStep> steps, std::uint8_t background, const std::string& source)
    : m_steps(std::move(steps)), m_background(background) {
  bool compressed = false, mapped = false;
  for (std::size_t k = 0; k < m_steps.size(); ++k) {
    const DisplayStep& step = m_steps[k];
    const std::string at = fmt::format("step {} (\"{}\")", k, display_step_name(step));
    require(!mapped, source, fmt::format("{} comes after the grey map, which must be last", at));
    std::visit(
        Overloaded{[&](const LogDecompression& s) {
                     require(k == 0, source, at + " must be the first step");
                     require(std::isfinite(s.dynamic_range_db) && s.dynamic_range_db > 0, source,
                             at + ": dynamic_range_db must be a positive number");
                   },
                   [&](const TimeGainCompensation& s) {
                     require(!compressed, source, at + ": gains act on the envelope, before the log compression");
                     check_points(s.depth_gain_db, source, "tgc", 0.0, 1e6, -200.0, 200.0);
                   },
                   [&](const OverallGain& s) {
                     require(!compressed, source, at + ": gains act on the envelope, before the log compression");
                     require(std::isfinite(s.gain_db) && std::abs(s.gain_db) <= 200.0, source,
                             at + ": gain_db must be a number within +-200 dB");
                   },
                   [&](const LogCompression& s) {
                     require(!compressed, source, at + ": there can be only one log compression");
                     require(std::isfinite(s.dynamic_range_db) && s.dynamic_range_db > 0 && s.dynamic_range_db <= 400,
                             source, at + ": dynamic_range_db must lie in (0, 400] dB");
                     compressed = true;
                   },
                   [&](const GreyMap& s) {
                     require(compressed, source, at + ": the grey map maps display levels, after the log compression");
                     check_points(s.level_grey, source, "grey_map", 0.0, 1.0, 0.0, 255.0);
                     mapped = true;
                   }},
        step);
  }
  require(compressed, source, "the chain needs a log compression (\"log\") step");
  fold();
}

void DisplayChain::fold() {
  for (const DisplayStep& step : m_steps) {
    if (const auto* d = std::get_if<LogDecompression>(&step)) m_decompress_range_db = d->dynamic_range_db;
    if (const auto* t = std::get_if<TimeGainCompensation>(&step)) m_tgc.push_back(*t);
    if (const auto* g = std::get_if<OverallGain>(&step)) m_gain_db += g->gain_db;
    if (const auto* c = std::get_if<LogCompression>(&step)) m_range_db = c->dynamic_range_db;
    if (const auto* m = std::get_if<GreyMap>(&step)) m_grey_map = *m;
  }
  const auto& curve = m_grey_map.level_grey;
  m_straight_grey_map = curve.size() == 2 && curve[0] == Vec2(0.0, 0.0) && curve[1] == Vec2(1.0, 255.0);
}

double DisplayChain::gains_db(double depth_mm) const {
  double db = m_gain_db;
  for (const TimeGainCompensation& t : m_tgc) db += t.gain_db(depth_mm);
  return db;
}

double DisplayChain::level(double value, double depth_mm) const {
  double db;
  if (m_decompress_range_db > 0)
    db = (value / 255.0 - 1.0) * m_decompress_range_db;
  else
    db = kDbPerLog2 * fast_log2(value);
  return std::clamp((db + gains_db(depth_mm) + m_range_db) / m_range_db, 0.0, 1.0);
}

std::uint8_t DisplayChain::grey_at(double value, double gain_db) const {
  if (m_straight_grey_map) {
    const auto v = static_cast<float>(value);
    const float db =
        m_decompress_range_db > 0 ? decompressed_db(v, static_cast<float>(m_decompress_range_db)) : fast_db(v);
    return straight_grey_db(db, static_cast<float>(gain_db), static_cast<float>(m_range_db));
  }
  double db;
  if (m_decompress_range_db > 0)
    db = (value / 255.0 - 1.0) * m_decompress_range_db;
  else
    db = kDbPerLog2 * fast_log2(value);
  const double level = std::clamp((db + gain_db + m_range_db) / m_range_db, 0.0, 1.0);
  return static_cast<std::uint8_t>(std::clamp(m_grey_map.grey(level), 0.0, 255.0) + 0.5);
}

std::uint8_t DisplayChain::grey(double value, double depth_mm) const {
  return grey_at(value, static_cast<float>(gains_db(depth_mm)));
}

std::vector<float> DisplayChain::gain_map(std::span<const float> depth_mm) const {
  std::vector<float> gains(depth_mm.size());
  for (std::size_t p = 0; p < gains.size(); ++p)
    gains[p] = std::isnan(depth_mm[p]) ? 0.0f : static_cast<float>(gains_db(depth_mm[p]));
  return gains;
}

void DisplayChain::apply(std::span<const float> values, std::span<const float> depth_mm, const PixelMask& field_of_view,
                         std::span<std::uint8_t> out, int threads) const {
  apply_with_gains(values, gain_map(depth_mm), field_of_view, out, threads);
}

void DisplayChain::apply_with_gains(std::span<const float> values, std::span<const float> gain_db,
                                    const PixelMask& field_of_view, std::span<std::uint8_t> out, int threads) const {
  const std::int64_t width = field_of_view.width(), height = field_of_view.height();
  const auto n = static_cast<std::size_t>(width * height);
  if (values.size() != n || gain_db.size() != n || out.size() != n)
    throw InputError(fmt::format("display chain: {} values, {} gains and {} outputs for a {} x {} field of view",
                                 values.size(), gain_db.size(), out.size(), width, height));
  parallel_for(height, threads, 16, [&](std::int64_t row_begin, std::int64_t row_end) {
    for (std::int64_t j = row_begin; j < row_end; ++j) {
      std::uint8_t* row = out.data() + j * width;
      std::fill_n(row, width, m_background);
      const float* v = values.data() + j * width;
      const float* g = gain_db.data() + j * width;
      const auto decompress = static_cast<float>(m_decompress_range_db), range = static_cast<float>(m_range_db);
      for (const PixelMask::Span span : field_of_view.row(j)) {
        const std::int64_t count = span.end - span.begin;
        if (m_straight_grey_map && decompress > 0)
          grey_span_decompressed(v + span.begin, g + span.begin, row + span.begin, count, decompress, range);
        else if (m_straight_grey_map)
          grey_span_log(v + span.begin, g + span.begin, row + span.begin, count, range);
        else
          for (std::int64_t i = span.begin; i < span.end; ++i) row[i] = grey_at(v[i], g[i]);
      }
    }
  });
}

}  // namespace warpslice
