#pragma once
// Which pixels of an image to compute, as sorted disjoint column spans per row. A probe's field
// of view is one; the slicer intersects its cross-sections' spans with it, so pixels outside are
// never sampled and a frame costs in proportion to the mask, not the rectangle.
#include <cstdint>
#include <span>
#include <vector>

namespace warpslice {

class PixelMask {
 public:
  struct Span {
    std::int32_t begin, end;  ///< columns [begin, end)
  };

  PixelMask() = default;

  /// Every pixel of a width x height image.
  static PixelMask full(std::int64_t width, std::int64_t height);

  /// The pixels (i, j) for which inside(i, j) is true, evaluated once per pixel: the mask is exact
  /// for the predicate by construction, whatever shape it has.
  template <class Inside>
  static PixelMask from_predicate(std::int64_t width, std::int64_t height, Inside&& inside) {
    PixelMask m(width, height);
    for (std::int64_t j = 0; j < height; ++j) {
      std::int64_t i = 0;
      while (i < width) {
        while (i < width && !inside(i, j)) ++i;
        const std::int64_t begin = i;
        while (i < width && inside(i, j)) ++i;
        if (begin < i) m.m_spans.push_back({static_cast<std::int32_t>(begin), static_cast<std::int32_t>(i)});
      }
      m.close_row(j);
    }
    return m;
  }

  std::int64_t width() const { return m_width; }
  std::int64_t height() const { return m_height; }
  /// Spans of row j, left to right.
  std::span<const Span> row(std::int64_t j) const {
    return {m_spans.data() + m_row_start[j], static_cast<std::size_t>(m_row_start[j + 1] - m_row_start[j])};
  }
  bool contains(std::int64_t i, std::int64_t j) const;
  /// Pixels inside the mask.
  std::int64_t num_pixels() const { return m_num_pixels; }

 private:
  PixelMask(std::int64_t width, std::int64_t height);
  void close_row(std::int64_t j);

  std::int64_t m_width = 0, m_height = 0, m_num_pixels = 0;
  std::vector<std::int64_t> m_row_start{0};  // CSR: row j's spans are m_spans[m_row_start[j] .. m_row_start[j+1])
  std::vector<Span> m_spans;
};

}  // namespace warpslice
