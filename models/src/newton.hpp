#pragma once
// Private: the quasi-static solver shared by the nonlinear models. Both models are energy
// minimizations (the corotational force R K (R^T x - X) is the exact gradient of its energy for
// the polar rotation), so Newton steps are taken with a backtracking line search on the energy
// and a positive-definite tangent: the energy never rises, so the solve cannot blow up. When a
// solve from the last state fails, the change of the boundary conditions is split into 2, 4, ...
// 64 substeps (continuation), as large rotations or deep indentations need.
#include <fmt/format.h>

#include <Eigen/SparseCholesky>

#include "elasticity.hpp"
#include "warpslice/models/fem.hpp"

namespace warpslice::models_detail {

/// Model interface: `double evaluate(u, forces, gradient*)` gives the energy (and the gradient
/// when asked) and remembers u; `const SparseMatrix& tangent(bool positive)` gives the lower
/// triangle of the Hessian there (no constraints), projected to positive semi-definite when
/// `positive` is set. The exact Hessian is tried first and the projection used if it is not
/// positive definite.
template <class Model>
class NewtonSolver {
 public:
  /// `force_floor`: the smallest force scale that counts (mN), so that a stress-free solution
  /// (rigid motion: no loads, no reactions) still has a meaningful relative imbalance.
  NewtonSolver(NewtonOptions options, double force_floor) : m_options(options), m_force_floor(force_floor) {}

  /// Moves u from its current boundary values to `prescribed` and the forces from `previous`
  /// to `forces`. Returns the report; u is left at the solution only if it converged.
  SolveReport solve(Model& model, Eigen::VectorXd& u, const std::vector<std::optional<double>>& prescribed,
                    const Eigen::VectorXd& previous_forces, const Eigen::VectorXd& forces) {
    SolveReport report;
    const Eigen::VectorXd start = u;
    for (int substeps = 1; substeps <= 64; substeps *= 2) {
      u = start;
      bool ok = true;
      for (int s = 1; s <= substeps && ok; ++s) {
        const double t = double(s) / substeps;
        std::vector<std::optional<double>> step_prescribed = prescribed;
        for (std::size_t d = 0; d < prescribed.size(); ++d)
          if (prescribed[d]) step_prescribed[d] = start[d] + t * (*prescribed[d] - start[d]);
        ok = newton(model, u, step_prescribed, previous_forces + t * (forces - previous_forces), report);
      }
      if (ok) {
        if (substeps > 1) report.message = fmt::format("converged in {} load substeps", substeps);
        report.converged = true;
        return report;
      }
    }
    u = start;
    report.converged = false;
    return report;
  }

 private:
  bool newton(Model& model, Eigen::VectorXd& u, const std::vector<std::optional<double>>& prescribed,
              const Eigen::VectorXd& forces, SolveReport& report) {
    for (std::size_t d = 0; d < prescribed.size(); ++d)
      if (prescribed[d]) u[static_cast<Eigen::Index>(d)] = *prescribed[d];
    Eigen::VectorXd gradient;
    double energy = model.evaluate(u, forces, &gradient);
    for (int iteration = 0;; ++iteration) {
      const double scale = load_scale(gradient, forces, prescribed);
      const double norm = free_norm(gradient, prescribed);
      report.residual = norm / scale;
      if (norm <= m_options.tolerance * scale) return true;
      if (iteration >= m_options.max_iterations) {
        report.message = fmt::format("no convergence in {} iterations (imbalance {:.3g} of the load scale)",
                                     iteration, norm / scale);
        return false;
      }
      ++report.iterations;
      // The factorization is reused (across iterations and frames) while it still contracts the
      // imbalance well; a fresh tangent costs a sparse factorization, a reused one two solves.
      const bool stale = !m_factored || m_pattern != pattern_of(prescribed) || norm > kRefactorRatio * m_last_norm;
      m_last_norm = norm;
      Eigen::VectorXd step = stale ? Eigen::VectorXd() : solve_step(gradient, prescribed);
      if (stale || !step.allFinite()) step = newton_step(model, gradient, prescribed);
      if (!step.allFinite()) {
        report.message = "the tangent stiffness could not be factored (too few constraints?)";
        return false;
      }
      const double slope = gradient.dot(step);
      double alpha = 1.0;
      bool accepted = false;
      Eigen::VectorXd trial_gradient;
      for (int halving = 0; halving < 40 && !accepted; ++halving, alpha *= 0.5) {
        const Eigen::VectorXd trial = u + alpha * step;
        const double trial_energy = model.evaluate(trial, forces, &trial_gradient);
        if (!std::isfinite(trial_energy)) continue;
        // Armijo on the energy; near the solution the energy's change drowns in its rounding, and
        // a step that keeps the energy within rounding and lowers the imbalance is taken.
        const double rounding = 1e-12 * (std::abs(energy) + std::abs(trial_energy));
        if (trial_energy <= energy + 1e-4 * alpha * slope ||
            (trial_energy <= energy + rounding && free_norm(trial_gradient, prescribed) < norm)) {
          u = trial;
          energy = trial_energy;
          gradient = trial_gradient;
          accepted = true;
        }
      }
      if (!accepted) {
        // At the energy's floor in floating point: the imbalance decides.
        if (norm <= 1e-7 * scale) return true;
        report.message = fmt::format("the line search found no step that lowers the energy (imbalance {:.3g} of "
                                     "the load scale)", norm / scale);
        return false;
      }
    }
  }

  Eigen::VectorXd newton_step(Model& model, const Eigen::VectorXd& gradient,
                              const std::vector<std::optional<double>>& prescribed) {
    Eigen::VectorXd step = newton_step(model.tangent(false), gradient, prescribed);
    return step.allFinite() ? step : newton_step(model.tangent(true), gradient, prescribed);
  }

  Eigen::VectorXd newton_step(SparseMatrix k, const Eigen::VectorXd& gradient,
                              const std::vector<std::optional<double>>& prescribed) {
    for (Eigen::Index col = 0; col < k.outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(k, col); it; ++it)
        if (prescribed[it.row()] || prescribed[col]) it.valueRef() = it.row() == col ? 1.0 : 0.0;
    if (!m_analyzed) m_solver.analyzePattern(k);
    m_analyzed = true;
    m_solver.factorize(k);
    const auto& pivots = m_solver.vectorD();
    m_factored = m_solver.info() == Eigen::Success && pivots.minCoeff() > 1e-12 * pivots.cwiseAbs().maxCoeff();
    m_pattern = pattern_of(prescribed);
    if (!m_factored) return Eigen::VectorXd::Constant(gradient.size(), std::numeric_limits<double>::quiet_NaN());
    return solve_step(gradient, prescribed);
  }

  static std::vector<bool> pattern_of(const std::vector<std::optional<double>>& prescribed) {
    std::vector<bool> pattern(prescribed.size());
    for (std::size_t d = 0; d < prescribed.size(); ++d) pattern[d] = prescribed[d].has_value();
    return pattern;
  }

  Eigen::VectorXd solve_step(const Eigen::VectorXd& gradient, const std::vector<std::optional<double>>& prescribed) {
    Eigen::VectorXd rhs = -gradient;
    for (std::size_t d = 0; d < prescribed.size(); ++d)
      if (prescribed[d]) rhs[static_cast<Eigen::Index>(d)] = 0.0;
    return m_solver.solve(rhs);
  }

  // The forces the problem is about: external loads and the reactions at prescribed components.
  double load_scale(const Eigen::VectorXd& gradient, const Eigen::VectorXd& forces,
                    const std::vector<std::optional<double>>& prescribed) const {
    double scale = forces.size() > 0 ? forces.cwiseAbs().maxCoeff() : 0.0;
    for (std::size_t d = 0; d < prescribed.size(); ++d)
      if (prescribed[d]) scale = std::max(scale, std::abs(gradient[static_cast<Eigen::Index>(d)] + forces[static_cast<Eigen::Index>(d)]));
    return std::max(scale, m_force_floor);
  }

  static constexpr double kRefactorRatio = 0.25;
  NewtonOptions m_options;
  double m_force_floor;
  bool m_factored = false;
  std::vector<bool> m_pattern;
  double m_last_norm = 0.0;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> m_solver;
  bool m_analyzed = false;
};

/// One quasi-static solve of a nonlinear model, warm-started from the node displacements `u`,
/// which are updated only if it converges.
template <class Model>
SolveReport solve_quasi_static(NewtonSolver<Model>& solver, Model& model, Loads& loads, std::span<Vec3> u) {
  const auto start = std::chrono::steady_clock::now();
  Eigen::VectorXd flat = flatten(u);
  SolveReport report = solver.solve(model, flat, loads.prescribed, loads.solved_forces, loads.forces);
  if (report.converged) {
    unflatten(flat, u);
    loads.solved_forces = loads.forces;
  }
  report.seconds = seconds_since(start);
  return report;
}

}  // namespace warpslice::models_detail
