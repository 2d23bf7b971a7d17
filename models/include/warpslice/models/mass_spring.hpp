#pragma once
// A mass-spring network behind DeformationSource (not a finite-element model: Poisson's ratio is
// not one of its parameters). Units: mm, kPa (E), mN.
#include <memory>
#include <string>
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/material.hpp"
#include "warpslice/models/newton_options.hpp"

namespace warpslice {

/// Springs on the edges of each element's linear sub-tets (a linear tet is its own; a 10-node tet
/// splits into eight, so springs join its mid-edge nodes; a hexahedron's two five-tet splits at
/// half weight put springs on its edges and face diagonals, without which it would shear
/// freely), rest length L0, stiffness k = sum over the sub-tets around the spring of
/// w E V / L0^2 (the volume-weighted rule of Van Gelder, 1998). Static equilibrium
/// by minimizing the spring energy with Newton (spring Hessians projected to be positive
/// semi-definite) and a backtracking line search on the energy, which cannot blow up. Poisson's
/// ratio is not a parameter of a spring network: it is ignored, one of the model's known errors.
class MassSpring final : public DeformationSource {
 public:
  MassSpring(const Mesh& mesh, MaterialMap materials, NewtonOptions options = {});
  MassSpring(const Mesh&&, MaterialMap, NewtonOptions = {}) = delete;  // keeps the mesh by reference
  ~MassSpring() override;
  std::string name() const override { return "mass-spring"; }
  void set_boundary_conditions(const BoundaryConditions& bc) override;
  SolveReport solve() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

}  // namespace warpslice
