#pragma once
// Small-strain linear FEM behind DeformationSource. Units: mm, kPa (E), mN.
#include <memory>
#include <string>
#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/material.hpp"

namespace warpslice {

/// Small-strain linear FEM on linear tets, 10-node tets (18-point rule) or hexahedra (2 x 2 x 2
/// Gauss; `MeanDilatation` (B-bar) takes the volumetric term on the mean dilatation against locking as
/// nu -> 0.5): assembled sparse stiffness, Dirichlet conditions by elimination, sparse Cholesky.
/// The factorization is kept while the constrained set only grows, so a new probe position costs
/// two triangular solves and a small dense correction.
class LinearFem final : public DeformationSource {
 public:
  LinearFem(const Mesh& mesh, MaterialMap materials, VolumetricIntegration integration = VolumetricIntegration::Full);
  LinearFem(const Mesh&&, MaterialMap,
            VolumetricIntegration = VolumetricIntegration::Full) = delete;  // kept by reference
  ~LinearFem() override;
  std::string name() const override { return "linear"; }
  void set_boundary_conditions(const BoundaryConditions& bc) override;
  SolveReport solve() override;

 private:
  friend class ProbeCondensation;  // reuses the factorization with candidate nodes constrained
  struct Impl;
  std::unique_ptr<Impl> m;
};

}  // namespace warpslice
