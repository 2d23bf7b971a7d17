#include "warpslice/models/material.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

MaterialMap MaterialMap::uniform(const Mesh& mesh, const Material& material) {
  return {{material}, std::vector<std::int32_t>(mesh.num_elements(), 0)};
}

void MaterialMap::validate(const Mesh& mesh, const std::string& source) const {
  if (element_material.size() != mesh.num_elements())
    throw InputError(
        fmt::format("{}: {} element materials for {} elements", source, element_material.size(), mesh.num_elements()));
  for (const Material& m : materials)
    if (!(m.youngs_modulus > 0.0) || !(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
      throw InputError(fmt::format("{}: material \"{}\" needs E > 0 and -1 < nu < 0.5, has E = {} kPa, nu = {}", source,
                                   m.name, m.youngs_modulus, m.poisson_ratio));
  for (std::size_t e = 0; e < element_material.size(); ++e)
    if (element_material[e] < 0 || static_cast<std::size_t>(element_material[e]) >= materials.size())
      throw InputError(fmt::format("{}: element {} has material index {}, but {} materials are defined", source, e,
                                   element_material[e], materials.size()));
}

}  // namespace warpslice
