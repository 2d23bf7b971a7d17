#pragma once
// The one interface every deformation source implements: set boundary conditions, solve (or
// step to the next frame), give node displacements. The slicer only ever sees the displacements,
// so any source drives it: prescribed, analytic, linear FEM, corotational FEM, mass-spring.
#include <span>
#include <string>
#include <vector>

#include "warpslice/core/mesh.hpp"
#include "warpslice/models/boundary_conditions.hpp"

namespace warpslice {

/// What a solve did. A source that gives up says so here; it never hides a failure.
struct SolveReport {
  double seconds = 0.0;
  int iterations = 0;
  double residual = 0.0;  ///< largest free-DOF force imbalance relative to the load scale
  bool converged = true;
  std::string message;
};

class DeformationSource {
 public:
  virtual ~DeformationSource() = default;
  virtual std::string name() const = 0;
  /// Conditions for the next solve(). Throws InputError on ids out of range or conflicts.
  virtual void set_boundary_conditions(const BoundaryConditions& bc) = 0;
  /// Computes the displacements for the current conditions, warm-started from the last ones.
  virtual SolveReport solve() = 0;

  /// Node displacements (mm) of the last solve(); zero before the first.
  std::span<const Vec3> displacements() const { return m_u; }
  /// Deformed positions x = X0 + u.
  std::vector<Vec3> deformed_nodes() const;
  const Mesh& mesh() const { return m_mesh; }

 protected:
  explicit DeformationSource(const Mesh& mesh) : m_mesh(mesh), m_u(mesh.num_nodes(), Vec3::Zero()) {}
  const Mesh& m_mesh;
  std::vector<Vec3> m_u;
};

/// Displacements given as data (e.g. the point data of a .vtu).
class PrescribedField final : public DeformationSource {
 public:
  /// Throws InputError naming `source` unless `displacement` has 3 finite components per node.
  PrescribedField(const Mesh& mesh, const DataArray& displacement, const std::string& source);
  PrescribedField(const Mesh&&, const DataArray&, const std::string&) = delete;  // keeps the mesh by reference
  std::string name() const override { return "prescribed"; }
  void set_boundary_conditions(const BoundaryConditions& bc) override;
  SolveReport solve() override { return {}; }
};

}  // namespace warpslice
