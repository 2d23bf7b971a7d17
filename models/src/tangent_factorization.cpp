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
  m_factored = m_solver.factor(a);
  ++m_factorizations;
  m_factor_seconds = seconds_from(start);
  // Until measured, a column is taken to cost 1/50 of the factorization (one solve measured
  // 1/40 to 1/63 of it on the phantom from 611 to 50 K nodes).
  m_column_seconds = m_factor_seconds / 50.0;
  m_base = constrained;
  m_pattern = constrained;
  m_columns.assign(constrained.size(), std::nullopt);
  m_extra.clear();
  return m_factored;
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
  const bool slower_than_refactoring =
      m_choice == RefactorChoice::ByMeasuredTimes && double(missing) * m_column_seconds > m_factor_seconds;
  if (extra.size() > kMaxExtra || slower_than_refactoring) return false;
  const auto n = static_cast<Eigen::Index>(m_base.size());
  if (missing > 0) {
    const auto start = std::chrono::steady_clock::now();
    Eigen::MatrixXd units = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(missing));
    std::vector<Eigen::Index> solved;
    for (Eigen::Index d : extra)
      if (!m_columns[d]) units(d, static_cast<Eigen::Index>(solved.size())) = 1.0, solved.push_back(d);
    const Eigen::MatrixXd w = m_solver.solve(units);
    for (std::size_t j = 0; j < solved.size(); ++j) m_columns[solved[j]] = w.col(static_cast<Eigen::Index>(j));
    m_column_seconds = seconds_from(start) / double(missing);
  }
  const auto k = static_cast<Eigen::Index>(extra.size());
  Eigen::MatrixXd columns(n, k);
  for (Eigen::Index j = 0; j < k; ++j) columns.col(j) = *m_columns[extra[j]];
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

bool TangentFactorization::solve(const Eigen::MatrixXd& r, const std::vector<bool>& constrained, Eigen::MatrixXd& x) {
  if (!set_pattern(constrained)) return false;
  Eigen::MatrixXd rhs = r;
  for (std::size_t d = 0; d < constrained.size(); ++d)
    if (m_base[d]) rhs.row(static_cast<Eigen::Index>(d)).setZero();
  x = m_solver.solve(rhs);
  if (!m_extra.empty()) x -= m_extra_columns * m_capacitance.solve(x(m_extra, Eigen::all));
  for (std::size_t d = 0; d < constrained.size(); ++d)
    if (constrained[d]) x.row(static_cast<Eigen::Index>(d)).setZero();  // exact zeros, not rounding
  return x.allFinite();
}

bool TangentFactorization::solve(const Eigen::VectorXd& r, const std::vector<bool>& constrained, Eigen::VectorXd& x) {
  Eigen::MatrixXd solved;
  if (!solve(Eigen::MatrixXd(r), constrained, solved)) return false;
  x = solved.col(0);
  return true;
}

}  // namespace warpslice::models_detail
