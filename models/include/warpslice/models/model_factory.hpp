#pragma once
// Deformation models by name, as the CLI's --model and scene files give them.
#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/fem.hpp"
#include "warpslice/models/material.hpp"

namespace warpslice {

/// Every deformation model the apps take by name (--model, a scene's "model.type"), in the order
/// they list them: "none" (the rest mesh), "condensed-linear" (ProbeCondensation onto the nodes
/// a probe can touch), then the ones make_deformation_model builds.
inline constexpr std::array<const char*, 5> kDeformationModels{"none", "condensed-linear", "linear", "corotational",
                                                               "mass-spring"};
/// The models make_deformation_model builds from a mesh and materials alone.
inline constexpr std::span<const char* const> kStandaloneDeformationModels{kDeformationModels.data() + 2, 3};

/// The names as strings (for a command line's choices).
std::vector<std::string> model_names(std::span<const char* const> models);
/// "a, b or c", for messages.
std::string model_name_list(std::span<const char* const> models);

/// One of kStandaloneDeformationModels (InputError naming them otherwise). The mesh and
/// materials must outlive the model. `newton` applies to the nonlinear ones.
std::unique_ptr<DeformationSource> make_deformation_model(
    const std::string& name, const Mesh& mesh, const MaterialMap& materials,
    VolumetricIntegration integration = VolumetricIntegration::Full, NewtonOptions newton = {});
std::unique_ptr<DeformationSource> make_deformation_model(const std::string&, const Mesh&&, const MaterialMap&,
                                                          VolumetricIntegration = VolumetricIntegration::Full,
                                                          NewtonOptions = {}) = delete;  // the model keeps the mesh

}  // namespace warpslice
