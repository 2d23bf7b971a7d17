#include "warpslice/core/pixel_mask.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/image_plane.hpp"

namespace warpslice {

PixelMask::PixelMask(std::int64_t width, std::int64_t height) : m_width(width), m_height(height) {
  if (width <= 0 || height <= 0 || width > ImagePlane::kMaxPixels / height)
    throw InputError(fmt::format("pixel mask: {} x {} pixels is not a valid image size", width, height));
  m_row_start.reserve(static_cast<std::size_t>(height) + 1);
}

PixelMask PixelMask::full(std::int64_t width, std::int64_t height) {
  PixelMask m(width, height);
  for (std::int64_t j = 0; j < height; ++j) {
    m.m_spans.push_back({0, static_cast<std::int32_t>(width)});
    m.close_row(j);
  }
  return m;
}

void PixelMask::close_row(std::int64_t j) {
  m_row_start.push_back(static_cast<std::int64_t>(m_spans.size()));
  for (const Span& s : row(j)) m_num_pixels += s.end - s.begin;
}

bool PixelMask::contains(std::int64_t i, std::int64_t j) const {
  if (j < 0 || j >= m_height) return false;
  for (const Span& s : row(j))
    if (i >= s.begin && i < s.end) return true;
  return false;
}

}  // namespace warpslice
