#include "warpslice/models/probe_contact.hpp"

#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

struct FaceFrame {
  Vec3 axis, lateral, across;
};

FaceFrame frame_of(const ProbeFace& p) {
  const Vec3 axis = p.axis.normalized();
  const Vec3 lateral = (p.lateral - p.lateral.dot(axis) * axis).normalized();
  return {axis, lateral, axis.cross(lateral)};
}

// Depth of the face surface along the axis at lateral offset s: a curved face recedes at its ends.
double face_depth(const ProbeFace& p, double depth, double s) {
  return p.radius > 0.0 ? depth - (p.radius - std::sqrt(p.radius * p.radius - s * s)) : depth;
}

// Calls visit(node, push) for boundary nodes under the face at `depth` that it pushes `push` mm.
template <class Visit>
void for_each_touched(const Mesh& mesh, const ProbeFace& p, double depth, Visit&& visit) {
  p.validate("probe");
  const FaceFrame f = frame_of(p);
  for (std::int32_t n : mesh.boundary_nodes()) {
    const Vec3 r = mesh.rest_nodes()[n] - p.centre;
    const double s = r.dot(f.lateral), t = r.dot(f.across), h = r.dot(f.axis);
    if (std::abs(s) > p.half_length || std::abs(t) > p.half_width) continue;
    const double push = face_depth(p, depth, s) - h;
    if (push > 0.0) visit(n, push * f.axis);
  }
}

}  // namespace

void ProbeFace::validate(const std::string& source) const {
  if (!centre.allFinite() || !axis.allFinite() || !lateral.allFinite() || !std::isfinite(depth) ||
      !std::isfinite(radius))
    throw InputError(fmt::format("{}: probe values must be finite", source));
  if (!(axis.norm() > 0.0) || !(axis.normalized().cross(lateral).norm() > 1e-6))
    throw InputError(fmt::format("{}: probe axis must be non-zero and not parallel to its lateral direction", source));
  if (!(half_length > 0.0) || !(half_width > 0.0))
    throw InputError(fmt::format("{}: probe half_length and half_width must be positive", source));
  if (radius != 0.0 && !(radius >= half_length))
    throw InputError(fmt::format("{}: a curved probe's radius ({} mm) must be at least its half length ({} mm)", source,
                                 radius, half_length));
}

ProbePose ProbeFace::pressed_pose() const {
  const FaceFrame f = frame_of(*this);
  return {centre + depth * f.axis, f.axis, f.lateral};
}

std::vector<PrescribedDisplacement> probe_contact(const Mesh& mesh, const ProbeFace& probe) {
  std::vector<PrescribedDisplacement> contact;
  for_each_touched(mesh, probe, probe.depth, [&](std::int32_t n, const Vec3& u) {
    contact.push_back({n, {u.x(), u.y(), u.z()}});
  });
  return contact;
}

std::vector<std::int32_t> probe_candidates(const Mesh& mesh, const ProbeFace& probe, double max_depth) {
  std::vector<std::int32_t> nodes;
  for_each_touched(mesh, probe, max_depth, [&](std::int32_t n, const Vec3&) { nodes.push_back(n); });
  return nodes;
}

}  // namespace warpslice
