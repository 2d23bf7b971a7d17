#pragma once
// Corotational FEM behind DeformationSource: large rotations, small strains. Units: mm, kPa (E), mN.
#include <memory>
#include <string>
#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/material.hpp"
#include "warpslice/models/newton_options.hpp"

namespace warpslice {

/// Corotational FEM on every element type: each element's small-strain stiffness (full or B-bar,
/// as for LinearFem) acts in a frame turned by one rotation R per element. For linear tets R is
/// the polar rotation of the deformation gradient (`polar_rotation`: the weakest axis flipped for
/// inverted elements, so R stays proper); for 10-node tets and hexahedra, whose deformation
/// gradient varies, R is the rotation at which the element's energy is stationary, found by
/// Newton from the polar rotation at the centroid, so that the forces stay the exact gradient of
/// the energy. Quasi-static equilibrium by Newton on the exact tangent (R K R^T where that is not
/// positive definite) with a backtracking line search on the energy, warm-started from the
/// previous solve; the last factored tangent is reused across iterations, frames and new contact
/// nodes while it converges fast.
class CorotationalFem final : public DeformationSource {
 public:
  CorotationalFem(const Mesh& mesh, MaterialMap materials, NewtonOptions options = {},
                  VolumetricIntegration integration = VolumetricIntegration::Full);
  CorotationalFem(const Mesh&&, MaterialMap, NewtonOptions = {},
                  VolumetricIntegration = VolumetricIntegration::Full) = delete;  // keeps the mesh by reference
  ~CorotationalFem() override;
  std::string name() const override { return "corotational"; }
  void set_boundary_conditions(const BoundaryConditions& bc) override;
  SolveReport solve() override;
  struct Impl;  // one per element type, in the source

 private:
  std::unique_ptr<Impl> m;
};

}  // namespace warpslice
