#include "warpslice/modalities/scan_geometry.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

ScanGeometry::ScanGeometry(const Probe& probe, int lines) : m_type(probe.type()), m_depth(probe.depth_mm) {
  probe.validate("probe");
  constexpr int kMaxLines = 65536;
  if (lines < 0 || lines == 1 || lines > kMaxLines)
    throw InputError(fmt::format("scan lines: need 0 (the default) or 2 to {} lines, got {}", kMaxLines, lines));
  const Probe::Grid grid = probe.grid();
  const double s = probe.spacing_mm;
  if (std::holds_alternative<LinearProbe>(probe.shape)) {
    // One line per column: the outermost columns are the outermost lines.
    m_lines = lines > 0 ? lines : static_cast<int>(std::min<std::int64_t>(grid.width, kMaxLines));
    const double half = static_cast<double>(grid.centre_column) * s;
    if (m_lines < 2 || !(half > 0))
      throw InputError(
          fmt::format("scan lines: a {} mm linear probe at {} mm spacing has a single column; it needs "
                      "at least two pixels across",
                      std::get<LinearProbe>(probe.shape).width_mm, s));
    m_first = -half;
    m_pitch = 2.0 * half / (m_lines - 1);
    return;
  }
  double fov = 0, arc_radius = 0;
  if (const auto* convex = std::get_if<CurvilinearProbe>(&probe.shape)) {
    fov = convex->fov_deg * std::numbers::pi / 180.0;
    m_radius = convex->radius_mm;
    arc_radius = m_radius + m_depth;
  } else {
    fov = std::get<PhasedProbe>(probe.shape).fov_deg * std::numbers::pi / 180.0;
    arc_radius = m_depth;
  }
  m_lines = lines > 0 ? lines : static_cast<int>(std::min<double>(kMaxLines, std::ceil(arc_radius * fov / s) + 1.0));
  m_first = -fov / 2;
  m_pitch = fov / (m_lines - 1);
}

Vec2 ScanGeometry::point_on_line(double line, double depth) const {
  const double at = m_first + line * m_pitch;
  if (m_type == ProbeType::Linear) return {at, depth};
  const double r = m_radius + depth;
  return {r * std::sin(at), r * std::cos(at) - m_radius};
}

Vec2 ScanGeometry::direction(double line) const {
  if (m_type == ProbeType::Linear) return {0.0, 1.0};
  const double at = m_first + line * m_pitch;
  return {std::sin(at), std::cos(at)};
}

Vec2 ScanGeometry::beam_coordinates(double lateral, double depth_below_face) const {
  if (m_type == ProbeType::Linear) return {(lateral - m_first) / m_pitch, depth_below_face};
  const double y = depth_below_face + m_radius;  // below the apex
  return {(std::atan2(lateral, y) - m_first) / m_pitch, std::hypot(lateral, y) - m_radius};
}

BeamMaps beam_maps(const Probe& probe, const ScanGeometry& scan) {
  const PixelMask fov = probe.field_of_view();
  BeamMaps maps;
  maps.width = fov.width();
  maps.height = fov.height();
  const auto n = static_cast<std::size_t>(maps.width * maps.height);
  maps.scan_line.assign(n, std::numeric_limits<float>::quiet_NaN());
  maps.depth_mm.assign(n, std::numeric_limits<float>::quiet_NaN());
  // Probe::pixel_position's formula, with the grid computed once.
  const Probe::Grid grid = probe.grid();
  const double s = probe.spacing_mm;
  for (std::int64_t j = 0; j < maps.height; ++j)
    for (const PixelMask::Span span : fov.row(j))
      for (std::int64_t i = span.begin; i < span.end; ++i) {
        const Vec2 b = scan.beam_coordinates(static_cast<double>(i - grid.centre_column) * s,
                                             static_cast<double>(j + grid.first_row) * s);
        const auto q = static_cast<std::size_t>(j * maps.width + i);
        maps.scan_line[q] = static_cast<float>(b.x());
        maps.depth_mm[q] = static_cast<float>(b.y());
      }
  return maps;
}

}  // namespace warpslice
