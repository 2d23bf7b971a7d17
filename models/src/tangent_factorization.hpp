#pragma once
// Private: a factored tangent stiffness that keeps solving while the set of constrained
// components grows. Along a probe path the tangent changes little from frame to frame, but the
// nodes in contact change often; a sparse factorization for every change is what kept the
// nonlinear models from real time.
//
// The matrix A is factored with a base set B constrained (identity rows). A set P = B + C is then
// solved by the capacitance method: with W = A^-1 E_C (one solve per component of C, cached) and
// G = E_C^T W, x = y - W G^-1 y_C where A y = r. A set that frees part of B cannot be solved this
// way; neither can one whose missing columns would cost more than a new factorization.
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "sparse_cholesky.hpp"

namespace warpslice::models_detail {

/// How solve() weighs the columns a new constraint set needs against a new factorization: by
/// their measured times (the models), or not at all, so that whether it refactors does not hang on
/// the machine's load (the tests of the capacitance solve itself).
enum class RefactorChoice { ByMeasuredTimes, NeverForTime };

class TangentFactorization {
 public:
  explicit TangentFactorization(RefactorChoice choice = RefactorChoice::ByMeasuredTimes) : m_choice(choice) {}

  /// Factors `lower` (lower triangle, no constraints applied) with `constrained` as the base.
  /// Returns false if the free block is not positive definite.
  bool factor(const SparseMatrix& lower, const std::vector<bool>& constrained);

  /// x with x_d = 0 where `constrained[d]` and A_ff x_f = r_f on the others. Returns false if
  /// this factorization cannot give it (see above); then a new one is needed.
  bool solve(const Eigen::VectorXd& r, const std::vector<bool>& constrained, Eigen::VectorXd& x);
  /// The same for many right-hand sides (the columns of r) at once.
  bool solve(const Eigen::MatrixXd& r, const std::vector<bool>& constrained, Eigen::MatrixXd& x);

  bool valid() const { return m_factored; }
  int factorizations() const { return m_factorizations; }

 private:
  bool set_pattern(const std::vector<bool>& constrained);

  RefactorChoice m_choice;
  SparseCholesky m_solver;
  bool m_factored = false;
  int m_factorizations = 0;
  double m_factor_seconds = 0.0, m_column_seconds = 0.0;  // measured, to choose between the two
  std::vector<bool> m_base, m_pattern;
  std::vector<std::optional<Eigen::VectorXd>> m_columns;  // per component: A^-1 e_d
  std::vector<Eigen::Index> m_extra;                      // C: constrained components outside the base
  Eigen::MatrixXd m_extra_columns;                        // W
  Eigen::LLT<Eigen::MatrixXd> m_capacitance;              // G
};

}  // namespace warpslice::models_detail
