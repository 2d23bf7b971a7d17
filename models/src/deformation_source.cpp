#include "warpslice/models/deformation_source.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

std::vector<Vec3> DeformationSource::deformed_nodes() const {
  std::vector<Vec3> x(m_u.size());
  for (std::size_t n = 0; n < x.size(); ++n) x[n] = m_mesh.rest_nodes()[n] + m_u[n];
  return x;
}

PrescribedField::PrescribedField(const Mesh& mesh, const DataArray& displacement, const std::string& source)
    : DeformationSource(mesh) {
  const std::vector<Vec3> x = warpslice::deformed_nodes(mesh, displacement, source);
  for (std::size_t n = 0; n < x.size(); ++n) m_u[n] = x[n] - mesh.rest_nodes()[n];
}

void PrescribedField::set_boundary_conditions(const BoundaryConditions& bc) {
  if (!bc.empty()) throw InputError("prescribed field: displacements read from a file take no boundary conditions");
}

}  // namespace warpslice
