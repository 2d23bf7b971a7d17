#pragma once
// Private: the quasi-static solver shared by the nonlinear models. Both models are energy
// minimizations (the corotational force R K (R^T x - X) is the exact gradient of its energy for
// the polar rotation), so Newton steps are taken with a backtracking line search on the energy
// and a positive-definite tangent: the energy never rises, so the solve cannot blow up. When a
// solve from the last state fails, the change of the boundary conditions is split into 2, 4, ...
// 64 substeps (continuation), as large rotations or deep indentations need.
//
// Most steps do not factor: the last factored tangent is reused, across iterations and frames and
// while nodes come into contact (TangentFactorization), as long as each step shrinks the
// imbalance to kReuseContraction of what it was. A step that does not is followed by a fresh
// factorization at the current state, so convergence stays quadratic where it has to be.
#include <fmt/format.h>

#include "elasticity.hpp"
#include "tangent_factorization.hpp"
#include "warpslice/models/newton_options.hpp"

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
    Eigen::VectorXd gradient;
    double energy = predict(model, u, prescribed, forces, gradient);
    for (int iteration = 0;; ++iteration) {
      const double scale = load_scale(gradient, forces, prescribed);
      const double norm = free_norm(gradient, prescribed);
      report.residual = norm / scale;
      if (norm <= m_options.tolerance * scale) return true;
      if (iteration >= m_options.max_iterations) {
        report.message = fmt::format("no convergence in {} iterations (imbalance {:.3g} of the load scale)", iteration,
                                     norm / scale);
        return false;
      }
      ++report.iterations;
      const std::vector<bool> pattern = constrained_components(prescribed);
      Eigen::VectorXd step;
      const bool reused = !m_refresh && m_tangent.solve(-gradient, pattern, step);
      if (!reused) step = newton_step(model, gradient, pattern);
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
      // A reused tangent that no longer contracts well is replaced at the next step.
      m_refresh = reused && !(accepted && free_norm(gradient, prescribed) <= kReuseContraction * norm);
      if (m_refresh && !accepted) continue;
      if (!accepted) {
        // At the energy's floor in floating point: the imbalance decides.
        if (norm <= 1e-7 * scale) return true;
        report.message = fmt::format(
            "the line search found no step that lowers the energy (imbalance {:.3g} of "
            "the load scale)",
            norm / scale);
        return false;
      }
    }
  }

  // Moves the prescribed components to their new values and the free ones along with them by
  // one linear step from the current state, A_ff du_f = -(g + A dc)_f with the factored tangent
  // A: moving only the prescribed nodes would crush the elements beside them (inverting them
  // for a step longer than an element), a state Newton then has to climb out of. Keeps whichever
  // of the two starts has the lower energy. Returns that energy and its gradient.
  double predict(Model& model, Eigen::VectorXd& u, const std::vector<std::optional<double>>& prescribed,
                 const Eigen::VectorXd& forces, Eigen::VectorXd& gradient) {
    Eigen::VectorXd change = Eigen::VectorXd::Zero(u.size());
    for (std::size_t d = 0; d < prescribed.size(); ++d)
      if (prescribed[d]) change[static_cast<Eigen::Index>(d)] = *prescribed[d] - u[static_cast<Eigen::Index>(d)];
    const Eigen::VectorXd plain = u + change;
    Eigen::VectorXd step;
    if (change.cwiseAbs().maxCoeff() > 0.0) {
      const std::vector<bool> pattern = constrained_components(prescribed);
      model.evaluate(u, forces, &gradient);
      bool solved =
          m_tangent.valid() && m_tangent.solve(Eigen::VectorXd(-(gradient + tangent_times(change))), pattern, step);
      if (!solved) {
        step = newton_step(model, gradient, pattern);  // factors the tangent at u
        solved =
            step.allFinite() && m_tangent.solve(Eigen::VectorXd(-(gradient + tangent_times(change))), pattern, step);
      }
      if (solved && step.allFinite()) {
        Eigen::VectorXd plain_gradient;
        const double plain_energy = model.evaluate(plain, forces, &plain_gradient);
        u = plain + step;
        const double predicted = model.evaluate(u, forces, &gradient);
        if (std::isfinite(predicted) && (predicted <= plain_energy || !std::isfinite(plain_energy))) return predicted;
      }
    }
    u = plain;
    return model.evaluate(u, forces, &gradient);
  }

  Eigen::VectorXd tangent_times(const Eigen::VectorXd& v) const {
    return m_tangent_matrix.selfadjointView<Eigen::Lower>() * v;
  }

  // Factors the exact tangent at the last evaluated state (its positive semi-definite projection
  // if the exact one is not positive definite) and solves for the step.
  Eigen::VectorXd newton_step(Model& model, const Eigen::VectorXd& gradient, const std::vector<bool>& pattern) {
    Eigen::VectorXd step;
    for (bool positive : {false, true}) {
      m_tangent_matrix = model.tangent(positive);
      if (m_tangent.factor(m_tangent_matrix, pattern) && m_tangent.solve(-gradient, pattern, step)) return step;
    }
    return Eigen::VectorXd::Constant(gradient.size(), std::numeric_limits<double>::quiet_NaN());
  }

  // The forces the problem is about: external loads and the reactions at prescribed components.
  double load_scale(const Eigen::VectorXd& gradient, const Eigen::VectorXd& forces,
                    const std::vector<std::optional<double>>& prescribed) const {
    double scale = forces.size() > 0 ? forces.cwiseAbs().maxCoeff() : 0.0;
    for (std::size_t d = 0; d < prescribed.size(); ++d)
      if (prescribed[d])
        scale =
            std::max(scale, std::abs(gradient[static_cast<Eigen::Index>(d)] + forces[static_cast<Eigen::Index>(d)]));
    return std::max(scale, m_force_floor);
  }

  static constexpr double kReuseContraction = 0.25;
  NewtonOptions m_options;
  double m_force_floor;
  TangentFactorization m_tangent;
  SparseMatrix m_tangent_matrix;  // what m_tangent factored (lower triangle)
  bool m_refresh = false;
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
