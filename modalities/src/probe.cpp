#include "warpslice/modalities/probe.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

#include "overloaded.hpp"

namespace warpslice {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

// The field of view's bounding box in (lateral, depth), mm: lateral within +-half_width.
struct Bounds {
  double half_width, depth_min, depth_max;
};

Bounds bounds_of(const Probe& p) {
  const double d = p.depth_mm;
  return std::visit(Overloaded{[&](const LinearProbe& s) {
                                 return Bounds{s.width_mm / 2, 0.0, d};
                               },
                               [&](const CurvilinearProbe& s) {
                                 const double h = s.fov_deg * kDegree / 2, r = s.radius_mm;
                                 // The top corners are the inner arc's ends, the bottom the outer arc's middle.
                                 return Bounds{(r + d) * std::sin(h), r * std::cos(h) - r, d};
                               },
                               [&](const PhasedProbe& s) {
                                 return Bounds{d * std::sin(s.fov_deg * kDegree / 2), 0.0, d};
                               }},
                    p.shape);
}

// Inside a wedge of half-angle h about +y from the apex at the origin, with the tolerance.
bool in_wedge(double x, double y, double half_angle) {
  return std::abs(x) * std::cos(half_angle) <= y * std::sin(half_angle) + Probe::kEdgeTolerance;
}

void require_positive(double value, const char* name, const std::string& source) {
  if (!std::isfinite(value) || !(value > 0.0))
    throw InputError(fmt::format("{}: {} must be a positive number, got {}", source, name, value));
}

void require_fov(double fov_deg, const std::string& source) {
  if (!std::isfinite(fov_deg) || !(fov_deg > 0.0) || !(fov_deg < 180.0))
    throw InputError(fmt::format("{}: fov_deg must lie strictly between 0 and 180 degrees, got {}", source, fov_deg));
}

}  // namespace

const char* probe_type_name(ProbeType type) {
  switch (type) {
    case ProbeType::Linear: return "linear";
    case ProbeType::Curvilinear: return "curvilinear";
    case ProbeType::Phased: return "phased";
  }
  return "?";
}

void Probe::validate(const std::string& source) const {
  pose.validate(source);
  require_positive(depth_mm, "depth_mm", source);
  require_positive(spacing_mm, "spacing_mm", source);
  require_positive(elevation_mm, "elevation_mm", source);
  std::visit(Overloaded{[&](const LinearProbe& s) { require_positive(s.width_mm, "width_mm", source); },
                        [&](const CurvilinearProbe& s) {
                          require_positive(s.radius_mm, "radius_mm", source);
                          require_fov(s.fov_deg, source);
                        },
                        [&](const PhasedProbe& s) {
                          require_fov(s.fov_deg, source);
                          require_positive(s.aperture_mm, "aperture_mm", source);
                        }},
             shape);
  // Size the image in floating point first, so that a tiny spacing cannot overflow the count.
  const Bounds b = bounds_of(*this);
  const double columns = 2.0 * std::floor((b.half_width + kEdgeTolerance) / spacing_mm) + 1.0;
  const double rows = std::floor((b.depth_max - b.depth_min) / spacing_mm) + 2.0;
  if (!(columns * rows <= static_cast<double>(ImagePlane::kMaxPixels)))
    throw InputError(fmt::format(
        "{}: a {:.4g} x {:.4g} mm field of view at {} mm spacing needs about {:.3g} pixels, "
        "over the limit of {}; use a coarser spacing_mm",
        source, 2 * b.half_width, b.depth_max - b.depth_min, spacing_mm, columns * rows, ImagePlane::kMaxPixels));
}

bool Probe::in_field_of_view(double x, double y) const {
  const double tol = kEdgeTolerance, d = depth_mm;
  return std::visit(
      Overloaded{[&](const LinearProbe& s) { return std::abs(x) <= s.width_mm / 2 + tol && y >= -tol && y <= d + tol; },
                 [&](const CurvilinearProbe& s) {
                   const double r = s.radius_mm, ya = y + r;  // depth below the apex
                   const double distance = std::hypot(x, ya);
                   return distance >= r - tol && distance <= r + d + tol && in_wedge(x, ya, s.fov_deg * kDegree / 2);
                 },
                 [&](const PhasedProbe& s) {
                   return y >= -tol && std::hypot(x, y) <= d + tol && in_wedge(x, y, s.fov_deg * kDegree / 2);
                 }},
      shape);
}

Probe::Grid Probe::grid() const {
  const Bounds b = bounds_of(*this);
  const double s = spacing_mm;
  Grid g;
  g.centre_column = static_cast<std::int64_t>(std::floor((b.half_width + kEdgeTolerance) / s));
  g.width = 2 * g.centre_column + 1;
  g.first_row = static_cast<std::int64_t>(std::ceil((b.depth_min - kEdgeTolerance) / s));
  const auto last_row = static_cast<std::int64_t>(std::floor((b.depth_max + kEdgeTolerance) / s));
  g.height = last_row - g.first_row + 1;
  return g;
}

namespace {

// Lateral offset and depth of pixel (i, j) on grid g with pixels of s mm.
Vec2 position_on(const Probe::Grid& g, double s, std::int64_t i, std::int64_t j) {
  return {static_cast<double>(i - g.centre_column) * s, static_cast<double>(j + g.first_row) * s};
}

}  // namespace

Vec2 Probe::pixel_position(std::int64_t i, std::int64_t j) const { return position_on(grid(), spacing_mm, i, j); }

ImagePlane Probe::image_plane() const {
  validate("probe");
  const Grid g = grid();
  ImagePlane plane;
  plane.u = pose.lateral;
  plane.v = pose.axis;
  plane.spacing = {spacing_mm, spacing_mm};
  plane.size = {g.width, g.height};
  plane.origin = pose.centre - static_cast<double>(g.centre_column) * spacing_mm * pose.lateral +
                 static_cast<double>(g.first_row) * spacing_mm * pose.axis;
  plane.validate("probe image plane");
  return plane;
}

PixelMask Probe::field_of_view() const {
  validate("probe");
  const Grid g = grid();
  return PixelMask::from_predicate(g.width, g.height, [&](std::int64_t i, std::int64_t j) {
    const Vec2 p = position_on(g, spacing_mm, i, j);
    return in_field_of_view(p.x(), p.y());
  });
}

double Probe::face_half_length() const {
  return std::visit(
      Overloaded{[](const LinearProbe& s) { return s.width_mm / 2; },
                 [](const CurvilinearProbe& s) { return s.radius_mm * std::sin(s.fov_deg * kDegree / 2); },
                 [](const PhasedProbe& s) { return s.aperture_mm / 2; }},
      shape);
}

ProbeFace Probe::contact_face(double indentation) const {
  ProbeFace face;
  face.centre = pose.centre - indentation * pose.axis;
  face.axis = pose.axis;
  face.lateral = pose.lateral;
  face.half_length = face_half_length();
  face.half_width = elevation_mm / 2;
  if (const auto* convex = std::get_if<CurvilinearProbe>(&shape)) face.radius = convex->radius_mm;
  face.depth = indentation;
  return face;
}

Probe probe_preset(const std::string& name) {
  Probe p;
  if (name == "linear-38") {
    p.shape = LinearProbe{38.0};
    p.depth_mm = 60.0, p.spacing_mm = 0.15;
  } else if (name == "convex-c5-2") {
    p.shape = CurvilinearProbe{49.6, 75.0};
    p.depth_mm = 120.0, p.spacing_mm = 0.3, p.elevation_mm = 12.0;
  } else if (name == "convex-60") {
    p.shape = CurvilinearProbe{60.0, 56.0};
    p.depth_mm = 120.0, p.spacing_mm = 0.3, p.elevation_mm = 12.0;
  } else if (name == "phased-p4-2") {
    p.shape = PhasedProbe{90.0, 20.0};
    p.depth_mm = 110.0, p.spacing_mm = 0.3, p.elevation_mm = 14.0;
  } else {
    std::string names;
    for (const std::string& n : probe_preset_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError(fmt::format("unknown probe preset \"{}\" (known: {})", name, names));
  }
  return p;
}

std::vector<std::string> probe_preset_names() { return {"linear-38", "convex-c5-2", "convex-60", "phased-p4-2"}; }

}  // namespace warpslice
