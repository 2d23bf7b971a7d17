#include "warpslice/models/model_factory.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/models/fem.hpp"

namespace warpslice {

std::unique_ptr<DeformationSource> make_deformation_model(const std::string& name, const Mesh& mesh,
                                                          const MaterialMap& materials,
                                                          VolumetricIntegration integration, NewtonOptions newton) {
  if (name == "linear") return std::make_unique<LinearFem>(mesh, materials, integration);
  if (name == "corotational") return std::make_unique<CorotationalFem>(mesh, materials, newton, integration);
  if (name == "mass-spring") return std::make_unique<MassSpring>(mesh, materials, newton);
  throw InputError(fmt::format("model \"{}\": use {}", name, model_name_list(kStandaloneDeformationModels)));
}

std::vector<std::string> model_names(std::span<const char* const> models) { return {models.begin(), models.end()}; }

std::string model_name_list(std::span<const char* const> models) {
  std::string list;
  for (std::size_t k = 0; k < models.size(); ++k)
    list += fmt::format("{}{}", k == 0 ? "" : k + 1 == models.size() ? " or " : ", ", models[k]);
  return list;
}

}  // namespace warpslice
