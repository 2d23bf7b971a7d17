#pragma once
// Private: per-element data shared by the FEM models.
#include <chrono>
#include <vector>

#include <Eigen/Dense>

#include "stiffness_assembly.hpp"
#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/models/boundary_conditions.hpp"
#include "warpslice/models/deformation_source.hpp"
#include "warpslice/models/material.hpp"

namespace warpslice::models_detail {

/// Small-strain stiffness of element e at rest, any element type (3 n x 3 n over its n nodes).
Eigen::MatrixXd element_stiffness(const Mesh& mesh, std::size_t e, const Material& material,
                                  VolumetricIntegration integration);

/// Force of a 1e-6 relative displacement of the stiffest spring or element: below this an
/// imbalance is numerical noise. `stiffness` is the largest stiffness entry (mN / mm).
double force_floor(const Mesh& mesh, double stiffness);

/// External forces as a 3N vector.
Eigen::VectorXd force_vector(const BoundaryConditions& bc, std::size_t num_nodes);

/// Boundary conditions as the solvers use them: the prescribed value of each component (3N), the
/// external forces (3N), and the forces of the last converged solve (where continuation starts).
struct Loads {
  std::vector<std::optional<double>> prescribed;
  Eigen::VectorXd forces, solved_forces;
  explicit Loads(std::size_t num_nodes)
      : prescribed(3 * num_nodes),
        forces(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * num_nodes))),
        solved_forces(forces) {}
  /// Validates (errors name `model`) and takes the conditions; leaves *this unchanged on error.
  void set(const BoundaryConditions& bc, std::size_t num_nodes, const std::string& model) {
    auto values = prescribed_dofs(bc, num_nodes, model);
    forces = force_vector(bc, num_nodes);
    prescribed = std::move(values);
  }
};

/// Which components are constrained (prescribed), as the factorizations take it.
std::vector<bool> constrained_components(const std::vector<std::optional<double>>& prescribed);

/// Largest absolute entry over the free (unprescribed) components.
double free_norm(const Eigen::VectorXd& v, const std::vector<std::optional<double>>& prescribed);

/// Flattens node vectors into 3N and back.
Eigen::VectorXd flatten(std::span<const Vec3> v);
void unflatten(const Eigen::VectorXd& flat, std::span<Vec3> v);

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace warpslice::models_detail
