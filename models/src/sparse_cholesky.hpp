#pragma once
// Private: the sparse Cholesky factorization every FEM model solves with. Small systems use
// Eigen's simplicial LDL^T; from kSupernodalNonzeros stored entries up, CHOLMOD's supernodal
// LL^T (dense BLAS kernels on the supernodes), when warpslice is built with it: 17x faster at
// 25 K unknowns on the phantom, and what makes 50 K-node meshes practical (docs/models.md).
// The switch counts entries, not unknowns: 10-node tets and hexahedra couple more nodes per
// row, and their factorizations grow faster. Measured on structured boxes (one thread), the two
// break even at 30-45 K entries: 2187 unknowns, 78 K entries of 10-node tets factor in 16 ms
// against 23 ms; 6591 unknowns of linear tets (134 K) in 63 against 259 ms.
#include <memory>

#include <Eigen/Dense>

#include "stiffness_assembly.hpp"

namespace warpslice::models_detail {

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  /// Factors the symmetric matrix given by its lower triangle. The symbolic analysis is done on
  /// the first call: later calls must keep the sparsity pattern. Returns false unless it is
  /// positive definite with every pivot above 1e-12 of the largest (a floating body, or an
  /// indefinite tangent, fails here).
  bool factor(const SparseMatrix& lower);
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  /// Many right-hand sides at once (blocked: much faster per column than one at a time).
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;

  /// Whether this build has the supernodal factorization.
  static bool has_supernodal();
  static constexpr Eigen::Index kSupernodalNonzeros = 60000;  ///< in the lower triangle

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

}  // namespace warpslice::models_detail
