#include "warpslice/models/analytic_field.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "warpslice/core/error.hpp"

namespace warpslice {

AnalyticField::AnalyticField(const Mesh& mesh, std::string name, std::function<Vec3(const Vec3&)> displacement)
    : DeformationSource(mesh), m_name(std::move(name)), m_field(std::move(displacement)) {
  solve();
}

void AnalyticField::set_boundary_conditions(const BoundaryConditions& bc) {
  if (!bc.empty()) throw InputError(fmt::format("{} field: a closed-form field takes no boundary conditions", m_name));
}

SolveReport AnalyticField::solve() {
  for (std::size_t n = 0; n < m_mesh.num_nodes(); ++n) m_u[n] = m_field(m_mesh.rest_nodes()[n]);
  return {};
}

AffineMap::AffineMap(const Mat3& linear, const Vec3& translation)
    : m_linear(linear), m_inverse(linear.inverse()), m_translation(translation) {
  if (!(std::abs(linear.determinant()) > 1e-12) || !m_inverse.allFinite())
    throw InputError(fmt::format("affine map: the linear part is singular (determinant {})", linear.determinant()));
}

AnalyticField affine_field(const Mesh& mesh, const AffineMap& map) {
  return AnalyticField(mesh, "affine", [map](const Vec3& x) { return map.displacement(x); });
}

AnalyticField rigid_rotation_field(const Mesh& mesh, const Vec3& axis, double angle, const Vec3& centre) {
  if (!(axis.norm() > 0.0)) throw InputError("rigid rotation: the axis must be non-zero");
  const Mat3 r = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return AnalyticField(mesh, "rigid-rotation",
                       [r, centre](const Vec3& x) { return Vec3(centre + r * (x - centre) - x); });
}

AnalyticField bending_field(const Mesh& mesh, double curvature, double z0) {
  if (!(curvature > 0.0)) throw InputError("bending: the curvature must be positive");
  const double radius = 1.0 / curvature;
  return AnalyticField(mesh, "bending", [radius, z0](const Vec3& x) {
    const double r = radius - (x.z() - z0);
    const double angle = x.x() / radius;
    const Vec3 bent(r * std::sin(angle), x.y(), z0 + radius - r * std::cos(angle));
    return Vec3(bent - x);
  });
}

Vec3 indentation_displacement(const IndentationParameters& p, const Vec3& rest) {
  const Vec3 axis = p.axis.normalized();
  const Vec3 lateral = (p.lateral - p.lateral.dot(axis) * axis).normalized();
  const Vec3 r = rest - p.contact_centre;
  const Vec3 elevational = axis.cross(lateral);
  const double along = std::max(0.0, std::abs(r.dot(lateral)) - p.half_length);
  const double across = r.dot(elevational);
  const double height = std::clamp((rest.z() - p.bottom_z) / (p.top_z - p.bottom_z), 0.0, 1.0);
  const double w2 = 2.0 * p.falloff * p.falloff;
  return p.depth * std::exp(-(along * along + across * across) / w2) * height * height * axis;
}

AnalyticField indentation_field(const Mesh& mesh, const IndentationParameters& p) {
  if (!(p.top_z > p.bottom_z)) throw InputError("indentation field: top_z must lie above bottom_z");
  if (!(p.falloff > 0.0)) throw InputError("indentation field: falloff must be positive");
  if (!(p.axis.norm() > 0.0) || !(p.axis.normalized().cross(p.lateral).norm() > 1e-9))
    throw InputError("indentation field: axis must be non-zero and not parallel to lateral");
  return AnalyticField(mesh, "analytic-indentation", [p](const Vec3& x) { return indentation_displacement(p, x); });
}

}  // namespace warpslice
