#include "tangent_factorization.hpp"

#include <chrono>

namespace warpslice::models_detail {

namespace {

double seconds_from(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Past this many extra components the dense W and G cost more memory and time than they save.
constexpr std::size_t kMaxExtra = 3000;

}  // namespace

bool TangentFactorization::factor(const SparseMatrix& lower, const std::vector<bool>& constrained) {
  const auto start = std::chrono::steady_clock::now();
  SparseMatrix a = lower;
  for (Eigen::Index col = 0; col < a.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(a, col); it; ++it)
      if (constrained[it.row()] || constrained[col]) it.valueRef() = it.row() == col ? 1.0 : 0.0;
  if (!m_analyzed) m_solver.analyzePattern(a);
  m_analyzed = true;
  m_solver.factorize(a);
  ++m_factorizations;
  m_factor_seconds = seconds_from(start);
  const auto& pivots = m_solver.vectorD();
  m_factored = m_solver.info() == Eigen::Success && pivots.size() > 0 &&
               pivots.minCoeff() > 1e-12 * pivots.cwiseAbs().maxCoeff();
  m_base = constrained;
  m_pattern = constrained;
  m_columns.assign(constrained.size(), std::nullopt);
  m_extra.clear();
  return m_factored;
}

const Eigen::VectorXd& TangentFactorization::column(Eigen::Index dof) {
  auto& cached = m_columns[static_cast<std::size_t>(dof)];
  if (!cached) {
    const auto start = std::chrono::steady_clock::now();
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m_base.size()));
    unit[dof] = 1.0;
    cached = m_solver.solve(unit);
    m_solve_seconds = seconds_from(start);
  }
  return *cached;
}

bool TangentFactorization::set_pattern(const std::vector<bool>& constrained) {
  if (!m_factored || constrained.size() != m_base.size()) return false;
  if (constrained == m_pattern) return true;
  std::vector<Eigen::Index> extra;
  std::size_t missing = 0;
  for (std::size_t d = 0; d < constrained.size(); ++d) {
    if (m_base[d] && !constrained[d]) return false;
    if (constrained[d] && !m_base[d]) {
      extra.push_back(static_cast<Eigen::Index>(d));
      missing += m_columns[d] ? 0 : 1;
    }
  }
  if (extra.size() > kMaxExtra || double(missing) * m_solve_seconds > m_factor_seconds) return false;
  const auto k = static_cast<Eigen::Index>(extra.size());
  Eigen::MatrixXd columns(static_cast<Eigen::Index>(m_base.size()), k);
  for (Eigen::Index j = 0; j < k; ++j) columns.col(j) = column(extra[j]);
  Eigen::MatrixXd g(k, k);
  for (Eigen::Index i = 0; i < k; ++i) g.row(i) = columns.row(extra[i]);
  Eigen::LLT<Eigen::MatrixXd> capacitance(g);
  if (capacitance.info() != Eigen::Success) return false;
  m_extra = std::move(extra);
  m_extra_columns = std::move(columns);
  m_capacitance = std::move(capacitance);
  m_pattern = constrained;
  return true;
}

bool TangentFactorization::solve(const Eigen::VectorXd& r, const std::vector<bool>& constrained, Eigen::VectorXd& x) {
  if (!set_pattern(constrained)) return false;
  Eigen::VectorXd rhs = r;
  for (std::size_t d = 0; d < constrained.size(); ++d)
    if (m_base[d]) rhs[static_cast<Eigen::Index>(d)] = 0.0;
  x = m_solver.solve(rhs);
  if (!m_extra.empty()) {
    Eigen::VectorXd at_extra(static_cast<Eigen::Index>(m_extra.size()));
    for (std::size_t i = 0; i < m_extra.size(); ++i) at_extra[static_cast<Eigen::Index>(i)] = x[m_extra[i]];
    x -= m_extra_columns * m_capacitance.solve(at_extra);
  }
  for (std::size_t d = 0; d < constrained.size(); ++d)
    if (constrained[d]) x[static_cast<Eigen::Index>(d)] = 0.0;  // exact zeros, not rounding
  return x.allFinite();
}

}  // namespace warpslice::models_detail
