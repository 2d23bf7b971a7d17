#pragma once
// The linear model condensed onto the nodes a probe can touch ("condensed-linear"). It reuses
// LinearFem's assembly and factorization, so its implementation lives beside LinearFem's, in
// models/src/linear_fem.cpp.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>
#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/material.hpp"

namespace warpslice {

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

}  // namespace warpslice
