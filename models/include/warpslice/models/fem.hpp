#pragma once
// Quasi-static elasticity: small-strain linear FEM, corotational FEM and a mass-spring network,
// each on every element type, all behind DeformationSource. Units: mm, kPa (E), mN.
#include <memory>

#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/material.hpp"

namespace warpslice {

/// Iteration control for the nonlinear models.
struct NewtonOptions {
  int max_iterations = 100;  ///< per load substep
  double tolerance = 1e-9;   ///< on the free-DOF force imbalance, relative to the load scale
};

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

/// The paper's real-time path: precomputes, once, the mesh's response to a unit force on every
/// component of the nodes a probe can touch (with `fixed` nodes held: a compliance basis), so that
/// a frame costs one small dense solve and product instead of a sparse solve, and only for the
/// nodes the frame needs. As a DeformationSource ("condensed-linear") it takes the conditions
/// it was condensed for: the same fixed nodes, every prescribed node a candidate with all three
/// components, once, and no forces; solve() then gives every node's displacement.
class ProbeCondensation final : public DeformationSource {
 public:
  /// `candidates`: every node the probe may touch. Cost: 3 x candidates sparse solves.
  ProbeCondensation(const Mesh& mesh, const MaterialMap& materials, std::span<const std::int32_t> fixed,
                    std::span<const std::int32_t> candidates,
                    VolumetricIntegration integration = VolumetricIntegration::Full);
  ProbeCondensation(const Mesh&&, const MaterialMap&, std::span<const std::int32_t>, std::span<const std::int32_t>,
                    VolumetricIntegration = VolumetricIntegration::Full) = delete;  // keeps the mesh by reference
  ~ProbeCondensation() override;
  std::string name() const override { return "condensed-linear"; }
  /// Throws InputError for fixed nodes other than those it was condensed with, a prescribed node
  /// that is not a candidate, lacks a component or comes twice, or any force (the basis holds no
  /// load but the probe's); the last accepted conditions stay.
  void set_boundary_conditions(const BoundaryConditions& bc) override;
  SolveReport solve() override;
  /// Displacements of `nodes` (all nodes if empty) when the candidates in `contact` move as
  /// prescribed and the other candidates are free (no force). Every contact node must be a
  /// candidate, with all three components given, once. Cost: a dense solve over the contact
  /// nodes' components and O(nodes x contact nodes), however many candidates there are, so a
  /// live probe can have every free surface node as a candidate.
  void displacements(std::span<const PrescribedDisplacement> contact, std::span<const std::int32_t> nodes,
                     std::span<Vec3> u) const;
  std::span<const std::int32_t> candidates() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
  std::vector<PrescribedDisplacement> m_contact;  // of the last set_boundary_conditions
};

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
