#include "warpslice/models/material.hpp"

#include <cmath>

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
  for (const Material& m : materials) {
    // Beyond these bounds no material exists (gels of 1 mPa to diamond's 1.2 TPa lie inside), and
    // the stiffness would overflow or vanish in assembly, to be reported later as a singular
    // system: the constant is named here instead.
    if (!(m.youngs_modulus >= kMinYoungsModulus && m.youngs_modulus <= kMaxYoungsModulus))
      throw InputError(
          fmt::format("{}: material \"{}\" has E = {} kPa; a Young's modulus needs {:g} kPa (1 mPa) <= E <= "
                      "{:g} kPa (10 TPa)",
                      source, m.name, m.youngs_modulus, kMinYoungsModulus, kMaxYoungsModulus));
    if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
      throw InputError(fmt::format("{}: material \"{}\" has nu = {}; a Poisson ratio needs -1 < nu < 0.5", source,
                                   m.name, m.poisson_ratio));
    if (!std::isfinite(m.lambda()) || !std::isfinite(m.mu()))
      throw InputError(
          fmt::format("{}: material \"{}\" (E = {} kPa, nu = {}) has Lame constants beyond a double's "
                      "range: take nu further from 0.5",
                      source, m.name, m.youngs_modulus, m.poisson_ratio));
  }
  for (std::size_t e = 0; e < element_material.size(); ++e)
    if (element_material[e] < 0 || static_cast<std::size_t>(element_material[e]) >= materials.size())
      throw InputError(fmt::format("{}: element {} has material index {}, but {} materials are defined", source, e,
                                   element_material[e], materials.size()));
}

}  // namespace warpslice
