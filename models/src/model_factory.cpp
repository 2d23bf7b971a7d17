#include "warpslice/models/model_factory.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/models/corotational_fem.hpp"
#include "warpslice/models/linear_fem.hpp"
#include "warpslice/models/mass_spring.hpp"
#include "warpslice/models/probe_condensation.hpp"

namespace warpslice {

std::unique_ptr<DeformationSource> make_deformation_model(const std::string& name, const Mesh& mesh,
                                                          const MaterialMap& materials, const ModelOptions& options) {
  if (name == "none") return nullptr;
  if (name == "condensed-linear")
    return std::make_unique<ProbeCondensation>(mesh, materials, options.fixed, options.candidates, options.integration);
  if (name == "linear") return std::make_unique<LinearFem>(mesh, materials, options.integration);
  if (name == "corotational")
    return std::make_unique<CorotationalFem>(mesh, materials, options.newton, options.integration);
  if (name == "mass-spring") return std::make_unique<MassSpring>(mesh, materials, options.newton);
  throw InputError(fmt::format("model \"{}\": use {}", name, model_name_list(kDeformationModels)));
}

std::unique_ptr<DeformationSource> make_deformation_model(const std::string& name, const Mesh& mesh,
                                                          const MaterialMap& materials,
                                                          VolumetricIntegration integration, NewtonOptions newton) {
  bool standalone = false;
  for (const char* m : kStandaloneDeformationModels) standalone = standalone || name == m;
  if (!standalone)
    throw InputError(fmt::format("model \"{}\": use {}", name, model_name_list(kStandaloneDeformationModels)));
  return make_deformation_model(name, mesh, materials, ModelOptions{integration, newton, {}, {}});
}

std::vector<std::string> model_names(std::span<const char* const> models) { return {models.begin(), models.end()}; }

std::string model_name_list(std::span<const char* const> models) {
  std::string list;
  for (std::size_t k = 0; k < models.size(); ++k)
    list += fmt::format("{}{}", k == 0 ? "" : k + 1 == models.size() ? " or " : ", ", models[k]);
  return list;
}

}  // namespace warpslice
