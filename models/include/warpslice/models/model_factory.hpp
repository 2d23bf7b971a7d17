#pragma once
// Deformation models by name, as the CLI's --model and scene files give them.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "warpslice/core/named_values.hpp"
#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/material.hpp"
#include "warpslice/models/newton_options.hpp"

namespace warpslice {

/// What files, command lines and Python call each volumetric integration (b-bar: mean dilatation).
inline constexpr std::array<NamedValue<VolumetricIntegration>, 2> kVolumetricIntegrationNames{
    {{"full", VolumetricIntegration::Full}, {"b-bar", VolumetricIntegration::MeanDilatation}}};

/// What a model is built from, besides its name.
enum class ModelInputs {
  Nothing,           ///< "none": the rest shape, nothing to solve
  MeshAndMaterials,  ///< a mesh and its materials alone: `warpslice deform` and Python run it
  ProbeCandidates,   ///< those, the fixed nodes and the nodes a probe can touch: a scene's probe
};

struct DeformationModelKind {
  const char* name;
  ModelInputs inputs;
};

/// Every deformation model the apps take by name (--model, a scene's "model.type"), in the order
/// they list them.
inline constexpr std::array<DeformationModelKind, 5> kDeformationModelKinds{{
    {"none", ModelInputs::Nothing},
    {"condensed-linear", ModelInputs::ProbeCandidates},
    {"linear", ModelInputs::MeshAndMaterials},
    {"corotational", ModelInputs::MeshAndMaterials},
    {"mass-spring", ModelInputs::MeshAndMaterials},
}};

namespace model_detail {
template <std::size_t N>
constexpr std::array<const char*, N> names_with(bool standalone_only) {
  std::array<const char*, N> names{};
  std::size_t k = 0;
  for (const DeformationModelKind& kind : kDeformationModelKinds)
    if (!standalone_only || kind.inputs == ModelInputs::MeshAndMaterials) names[k++] = kind.name;
  return names;
}
constexpr std::size_t standalone_count() {
  std::size_t n = 0;
  for (const DeformationModelKind& kind : kDeformationModelKinds) n += kind.inputs == ModelInputs::MeshAndMaterials;
  return n;
}
}  // namespace model_detail

/// The names of kDeformationModelKinds, in its order (a list for a menu).
inline constexpr std::array<const char*, kDeformationModelKinds.size()> kDeformationModels =
    model_detail::names_with<kDeformationModelKinds.size()>(false);
/// The models built from a mesh and materials alone (ModelInputs::MeshAndMaterials).
inline constexpr std::array<const char*, model_detail::standalone_count()> kStandaloneDeformationModels =
    model_detail::names_with<model_detail::standalone_count()>(true);

/// The names as strings (for a command line's choices).
std::vector<std::string> model_names(std::span<const char* const> models);
/// "a, b or c", for messages.
std::string model_name_list(std::span<const char* const> models);

/// What a model may need besides a mesh and materials.
struct ModelOptions {
  VolumetricIntegration integration = VolumetricIntegration::Full;  ///< linear, corotational, condensed-linear
  NewtonOptions newton;                                             ///< corotational, mass-spring
  std::span<const std::int32_t> fixed;       ///< condensed-linear: the fixed nodes it is condensed with
  std::span<const std::int32_t> candidates;  ///< condensed-linear: every node the probe may touch
};

/// Any of kDeformationModelKinds by name (InputError naming them otherwise); "none" is no model
/// at all, a null pointer: the rest shape. The mesh and materials must outlive the model.
std::unique_ptr<DeformationSource> make_deformation_model(const std::string& name, const Mesh& mesh,
                                                          const MaterialMap& materials, const ModelOptions& options);
std::unique_ptr<DeformationSource> make_deformation_model(const std::string&, const Mesh&&, const MaterialMap&,
                                                          const ModelOptions&) = delete;  // the model keeps the mesh
/// One of kStandaloneDeformationModels (InputError naming them otherwise).
std::unique_ptr<DeformationSource> make_deformation_model(
    const std::string& name, const Mesh& mesh, const MaterialMap& materials,
    VolumetricIntegration integration = VolumetricIntegration::Full, NewtonOptions newton = {});
std::unique_ptr<DeformationSource> make_deformation_model(const std::string&, const Mesh&&, const MaterialMap&,
                                                          VolumetricIntegration = VolumetricIntegration::Full,
                                                          NewtonOptions = {}) = delete;  // the model keeps the mesh

}  // namespace warpslice
