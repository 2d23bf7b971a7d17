#include "warpslice/models/analytic_field.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

std::vector<Vec3> DeformationSource::deformed_nodes(const Mesh& mesh) const {
  std::vector<Vec3> u(mesh.num_nodes());
  displacements(mesh, u);
  for (std::size_t n = 0; n < u.size(); ++n) u[n] += mesh.rest_nodes()[n];
  return u;
}

AffineField::AffineField(const Mat3& linear, const Vec3& translation)
    : m_linear(linear), m_inverse(linear.inverse()), m_translation(translation) {
  if (!(std::abs(linear.determinant()) > 1e-12) || !m_inverse.allFinite())
    throw InputError(fmt::format("affine field: the linear part is singular (determinant {})", linear.determinant()));
}

void AffineField::displacements(const Mesh& mesh, std::span<Vec3> u) const {
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) u[n] = deformed(mesh.rest_nodes()[n]) - mesh.rest_nodes()[n];
}

IndentationField::IndentationField(const IndentationParameters& parameters) : m_p(parameters) {
  if (!(m_p.top_z > m_p.bottom_z)) throw InputError("indentation field: top_z must lie above bottom_z");
  if (!(m_p.falloff > 0.0)) throw InputError("indentation field: falloff must be positive");
  m_p.axis.normalize();
  m_p.lateral = (m_p.lateral - m_p.lateral.dot(m_p.axis) * m_p.axis).normalized();
}

Vec3 IndentationField::displacement(const Vec3& rest) const {
  const Vec3 r = rest - m_p.contact_centre;
  const Vec3 elevational = m_p.axis.cross(m_p.lateral);
  const double along = std::max(0.0, std::abs(r.dot(m_p.lateral)) - m_p.half_length);
  const double across = r.dot(elevational);
  const double height = std::clamp((rest.z() - m_p.bottom_z) / (m_p.top_z - m_p.bottom_z), 0.0, 1.0);
  const double w2 = 2.0 * m_p.falloff * m_p.falloff;
  const double weight = std::exp(-(along * along + across * across) / w2) * height * height;
  return m_p.depth * weight * m_p.axis;
}

void IndentationField::displacements(const Mesh& mesh, std::span<Vec3> u) const {
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) u[n] = displacement(mesh.rest_nodes()[n]);
}

}  // namespace warpslice
