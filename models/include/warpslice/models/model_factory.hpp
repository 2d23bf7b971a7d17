#pragma once
// Deformation models by name, as the CLI's --model and scene files give them.
#include <memory>
#include <string>

#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/fem.hpp"
#include "warpslice/models/material.hpp"

namespace warpslice {

/// "linear", "corotational" or "mass-spring" (InputError naming the others). The mesh and
/// materials must outlive the model. `newton` applies to the nonlinear ones.
std::unique_ptr<DeformationSource> make_deformation_model(const std::string& name, const Mesh& mesh,
                                                          const MaterialMap& materials,
                                                          VolumetricIntegration integration = VolumetricIntegration::Full,
                                                          NewtonOptions newton = {});

}  // namespace warpslice
