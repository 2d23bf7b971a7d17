#include "sparse_cholesky.hpp"

#include <optional>

#include <Eigen/SparseCholesky>
#ifdef WARPSLICE_WITH_CHOLMOD
#include <Eigen/CholmodSupport>
#endif

namespace warpslice::models_detail {

namespace {

constexpr double kPivotRatio = 1e-12;

#ifdef WARPSLICE_WITH_CHOLMOD
// CHOLMOD's supernodal LL^T, with the pivot test the simplicial path makes: cholmod_rcond is
// (min diag L / max diag L)^2, the ratio of the smallest to the largest LDL^T pivot.
class SupernodalLlt : public Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> {
 public:
  // An indefinite tangent is an expected outcome (the caller falls back to a positive one), not
  // something for CHOLMOD to print on stdout.
  SupernodalLlt() { this->cholmod().print = 0; }
  double pivot_ratio() { return this->m_cholmodFactor ? cholmod_rcond(this->m_cholmodFactor, &this->cholmod()) : 0.0; }
};
#endif

}  // namespace

struct SparseCholesky::Impl {
  std::optional<Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower>> simplicial;
#ifdef WARPSLICE_WITH_CHOLMOD
  std::optional<SupernodalLlt> supernodal;
#endif
};

SparseCholesky::SparseCholesky() : m(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

bool SparseCholesky::has_supernodal() {
#ifdef WARPSLICE_WITH_CHOLMOD
  return true;
#else
  return false;
#endif
}

bool SparseCholesky::factor(const SparseMatrix& lower) {
#ifdef WARPSLICE_WITH_CHOLMOD
  if (m->supernodal || (!m->simplicial && lower.nonZeros() >= kSupernodalNonzeros)) {
    if (!m->supernodal) m->supernodal.emplace().analyzePattern(lower);
    m->supernodal->factorize(lower);
    return m->supernodal->info() == Eigen::Success && m->supernodal->pivot_ratio() > kPivotRatio;
  }
#endif
  if (!m->simplicial) m->simplicial.emplace().analyzePattern(lower);
  m->simplicial->factorize(lower);
  const auto& pivots = m->simplicial->vectorD();
  return m->simplicial->info() == Eigen::Success && pivots.size() > 0 &&
         pivots.minCoeff() > kPivotRatio * pivots.cwiseAbs().maxCoeff();
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) const {
#ifdef WARPSLICE_WITH_CHOLMOD
  if (m->supernodal) return m->supernodal->solve(b);
#endif
  return m->simplicial->solve(b);
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& b) const {
#ifdef WARPSLICE_WITH_CHOLMOD
  if (m->supernodal) return m->supernodal->solve(b);
#endif
  return m->simplicial->solve(b);
}

}  // namespace warpslice::models_detail
