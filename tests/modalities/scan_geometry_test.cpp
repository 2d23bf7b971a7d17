#include "warpslice/modalities/scan_geometry.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

TEST(ScanGeometry, LinearLinesRunThroughTheColumnsAndDepthIsTheRow) {
  Probe p;
  p.shape = LinearProbe{20.0};
  p.depth_mm = 30.0;
  p.spacing_mm = 0.5;
  const ScanGeometry scan(p);
  const Probe::Grid g = p.grid();
  EXPECT_EQ(scan.num_lines(), g.width);
  const BeamMaps maps = beam_maps(p, scan);
  for (std::int64_t j = 0; j < maps.height; ++j)
    for (std::int64_t i = 0; i < maps.width; ++i) {
      const auto q = static_cast<std::size_t>(j * maps.width + i);
      EXPECT_NEAR(maps.scan_line[q], double(i), 1e-5);
      EXPECT_NEAR(maps.depth_mm[q], 0.5 * double(j), 1e-5);
    }
  const Vec2 point = scan.point_on_line(3.0, 7.25);
  EXPECT_NEAR(point.x(), (3.0 - double(g.centre_column)) * 0.5, 1e-12);
  EXPECT_EQ(point.y(), 7.25);
}

TEST(ScanGeometry, ConvexAndPhasedLinesAreRaysFromTheApex) {
  for (const char* preset : {"convex-c5-2", "phased-p4-2"}) {
    const Probe p = probe_preset(preset);
    const ScanGeometry scan(p);
    const bool convex = p.type() == ProbeType::Curvilinear;
    const double radius = convex ? std::get<CurvilinearProbe>(p.shape).radius_mm : 0.0;
    const double fov = (convex ? std::get<CurvilinearProbe>(p.shape).fov_deg : std::get<PhasedProbe>(p.shape).fov_deg) *
                       std::numbers::pi / 180.0;
    const double pitch = fov / (scan.num_lines() - 1);
    // Neighbouring lines at most one pixel apart at the deepest point.
    EXPECT_LE((radius + p.depth_mm) * pitch, p.spacing_mm * (1 + 1e-12)) << preset;
    const BeamMaps maps = beam_maps(p, scan);
    const PixelMask fov_mask = p.field_of_view();
    std::int64_t checked = 0;
    for (std::int64_t j = 0; j < maps.height; ++j)
      for (std::int64_t i = 0; i < maps.width; ++i) {
        const auto q = static_cast<std::size_t>(j * maps.width + i);
        if (!fov_mask.contains(i, j)) {
          EXPECT_TRUE(std::isnan(maps.depth_mm[q]));
          continue;
        }
        const Vec2 x = p.pixel_position(i, j);
        const double below_apex = x.y() + radius;
        EXPECT_NEAR(maps.depth_mm[q], std::hypot(x.x(), below_apex) - radius, 2e-5 * (1 + maps.depth_mm[q]));
        EXPECT_NEAR(maps.scan_line[q], (std::atan2(x.x(), below_apex) + fov / 2) / pitch, 1e-3);
        EXPECT_GE(maps.scan_line[q], -1e-3);
        EXPECT_LE(maps.scan_line[q], scan.num_lines() - 1 + 1e-3);
        // point_on_line inverts beam_coordinates.
        const Vec2 back = scan.point_on_line(maps.scan_line[q], maps.depth_mm[q]);
        EXPECT_NEAR(back.x(), x.x(), 1e-3);
        EXPECT_NEAR(back.y(), x.y(), 1e-3);
        ++checked;
      }
    EXPECT_EQ(checked, fov_mask.num_pixels());
    // The centre line is the axis.
    const Vec2 d = scan.direction((scan.num_lines() - 1) / 2.0);
    EXPECT_NEAR(d.x(), 0.0, 1e-12);
    EXPECT_NEAR(d.y(), 1.0, 1e-12);
  }
}

TEST(ScanGeometry, RejectsBadLineCounts) {
  const Probe p = probe_preset("linear-38");
  EXPECT_THROW(ScanGeometry(p, 1), InputError);
  EXPECT_THROW(ScanGeometry(p, -3), InputError);
  EXPECT_EQ(ScanGeometry(p, 64).num_lines(), 64);
  Probe narrow = p;
  narrow.shape = LinearProbe{0.3};  // one column at 0.15 mm... at 0.2 mm: a single line
  narrow.spacing_mm = 0.2;
  EXPECT_THROW(ScanGeometry{narrow}, InputError);
}

}  // namespace
}  // namespace warpslice
