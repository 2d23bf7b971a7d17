#include "warpslice/models/model_factory.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/models/fem.hpp"

namespace warpslice {

std::unique_ptr<DeformationSource> make_deformation_model(const std::string& name, const Mesh& mesh,
                                                          const MaterialMap& materials, VolumetricIntegration integration,
                                                          NewtonOptions newton) {
  if (name == "linear") return std::make_unique<LinearFem>(mesh, materials, integration);
  if (name == "corotational") return std::make_unique<CorotationalFem>(mesh, materials, newton, integration);
  if (name == "mass-spring") return std::make_unique<MassSpring>(mesh, materials, newton);
  throw InputError(fmt::format("model \"{}\": use linear, corotational or mass-spring", name));
}

}  // namespace warpslice
