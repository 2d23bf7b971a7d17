#include "probe_controller.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace warpslice::probe_demo {
namespace {

bool same(const ProbePose& a, const ProbePose& b) {
  return a.centre == b.centre && a.axis == b.axis && a.lateral == b.lateral;
}

Vec3 turned(const Vec3& v, const Vec3& about, double angle) { return Eigen::AngleAxisd(angle, about.normalized()) * v; }

}  // namespace

ProbeController::ProbeController(const ProbePose& start, const SurfaceFollower* surface, MotionRates rates)
    : m_surface(surface), m_rates(rates) {
  start.validate("probe start pose");
  const ProbePose p = start;
  if (m_surface) {
    // The surface nearest the face: the part of the body the probe is put on.
    const auto entry = m_surface->entry_distance(p.centre - m_reach * p.axis, p.axis, m_reach);
    m_over_surface = entry.has_value();
    if (entry) m_indentation = std::clamp(m_reach - *entry, -kMaxLift, kMaxPress);
  }
  m_pose = m_start = p;
  m_start_indentation = m_indentation;
}

bool ProbeController::settle(ProbePose moved, double indentation) {
  moved.axis.normalize();
  moved.lateral = (moved.lateral - moved.lateral.dot(moved.axis) * moved.axis).normalized();
  indentation = std::clamp(indentation, -kMaxLift, kMaxPress);
  if (m_surface) {
    // Contact-following: the face goes back to the surface under it, at the same indentation.
    // The crossing nearest where the surface was (the part of the body the probe is on).
    const auto entry =
        m_surface->entry_distance(moved.centre - m_reach * moved.axis, moved.axis,
                                  m_over_surface ? std::optional<double>(m_reach - indentation) : std::nullopt);
    m_over_surface = entry.has_value();
    if (entry) moved.centre += (indentation - (m_reach - *entry)) * moved.axis;
  }
  m_indentation = indentation;
  if (same(moved, m_pose)) return false;
  m_pose = moved;
  return true;
}

bool ProbeController::apply(const ProbeInput& in, double dt_s) {
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return false;
  const auto clamp1 = [](double v) { return std::isfinite(v) ? std::clamp(v, -1.0, 1.0) : 0.0; };
  const double scale = in.fine ? m_rates.fine : 1.0;
  const double slide = m_rates.slide_mm_per_s * scale * dt_s, turn = m_rates.turn_rad_per_s * scale * dt_s;
  const double press = clamp1(in.press) * m_rates.press_mm_per_s * scale * dt_s;
  if (in.slide_lateral == 0 && in.slide_across == 0 && press == 0 && in.rotate == 0 && in.tilt == 0 && in.rock == 0)
    return false;
  ProbePose p = m_pose;
  const Vec3 across = p.lateral.cross(p.axis);  // the plane's normal: -elevation
  p.centre += slide * (clamp1(in.slide_lateral) * p.lateral + clamp1(in.slide_across) * across);
  p.lateral = turned(p.lateral, p.axis, clamp1(in.rotate) * turn);
  const Vec3 lateral = p.lateral, normal = p.lateral.cross(p.axis);
  p.axis = turned(p.axis, lateral, clamp1(in.tilt) * turn);
  p.axis = turned(p.axis, normal, clamp1(in.rock) * turn);
  p.lateral = turned(p.lateral, normal, clamp1(in.rock) * turn);
  p.centre += press * p.axis;
  return settle(p, m_indentation + press);
}

bool ProbeController::drag_image(double right_mm, double up_mm) {
  if (!std::isfinite(right_mm) || !std::isfinite(up_mm) || (right_mm == 0 && up_mm == 0)) return false;
  ProbePose p = m_pose;
  p.centre -= right_mm * p.lateral;
  p.centre += up_mm * p.axis;
  return settle(p, m_indentation + up_mm);
}

void ProbeController::reset() {
  m_pose = m_start;
  m_indentation = m_start_indentation;
  if (m_surface)
    m_over_surface = m_surface->entry_distance(m_pose.centre - m_reach * m_pose.axis, m_pose.axis, m_reach).has_value();
}

}  // namespace warpslice::probe_demo
