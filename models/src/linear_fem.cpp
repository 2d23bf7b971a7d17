#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include "elasticity.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/models/fem.hpp"

namespace warpslice {

using namespace models_detail;

struct LinearFem::Impl {
  StiffnessAssembly assembly;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> solver;
  Loads loads;
  std::vector<bool> factored_pattern;  // which components were constrained at the last factorization
  bool analyzed = false;

  Impl(const Mesh& mesh, const MaterialMap& materials) : assembly(mesh), loads(mesh.num_nodes()) {
    const ElasticElements elements(mesh, materials);
    assembly.assemble([&](std::size_t e) { return elements.stiffness[e]; });
  }

  // Factors K with the current constraints unless the same components were factored before.
  void factor() {
    std::vector<bool> pattern(loads.prescribed.size());
    for (std::size_t d = 0; d < pattern.size(); ++d) pattern[d] = loads.prescribed[d].has_value();
    if (analyzed && pattern == factored_pattern) return;
    const SparseMatrix& k = assembly.constrained(loads.prescribed);
    if (!analyzed) solver.analyzePattern(k);
    analyzed = true;
    solver.factorize(k);
    factored_pattern = pattern;
    if (solver.info() != Eigen::Success) {
      factored_pattern.clear();
      throw InputError("linear FEM: the stiffness matrix could not be factored");
    }
  }
};

LinearFem::LinearFem(const Mesh& mesh, MaterialMap materials) : DeformationSource(mesh), m(std::make_unique<Impl>(mesh, materials)) {}
LinearFem::~LinearFem() = default;

void LinearFem::set_boundary_conditions(const BoundaryConditions& bc) { m->loads.set(bc, m_mesh.num_nodes(), "linear FEM"); }

SolveReport LinearFem::solve() {
  const auto start = std::chrono::steady_clock::now();
  SolveReport report;
  report.iterations = 1;
  // Without enough constraints the free block is singular (rigid motions): LDL^T then shows
  // a zero or negative pivot for an SPD-expected system.
  m->factor();
  const Eigen::VectorXd u = m->solver.solve(m->assembly.right_hand_side(m->loads.prescribed, m->loads.forces));
  const Eigen::VectorXd internal = m->assembly.multiply(u);
  const Eigen::VectorXd residual = m->loads.forces - internal;
  const double scale = std::max({m->loads.forces.cwiseAbs().maxCoeff(), internal.cwiseAbs().maxCoeff(), 1e-300});
  report.residual = free_norm(residual, m->loads.prescribed) / scale;
  const auto& pivots = m->solver.vectorD();
  report.converged = u.allFinite() && report.residual < 1e-6 && pivots.minCoeff() > 1e-12 * pivots.cwiseAbs().maxCoeff();
  if (!report.converged) {
    report.message = "the system is singular or indefinite: fix enough nodes to remove rigid motions";
    report.seconds = seconds_since(start);
    return report;
  }
  unflatten(u, m_u);
  report.seconds = seconds_since(start);
  return report;
}

struct ProbeCondensation::Impl {
  std::vector<std::int32_t> candidates;
  std::vector<std::int32_t> candidate_slot;  // node -> index in candidates, or -1
  // response(3 * node + a, 3 * slot + b): displacement component a of node when component b of
  // candidate `slot` moves by 1 mm and every other candidate and fixed node stays.
  Eigen::MatrixXd response;
  // reaction(3 * slot + a, 3 * other + b): force on candidate `slot` for that unit displacement.
  Eigen::MatrixXd reaction;
};

ProbeCondensation::ProbeCondensation(const Mesh& mesh, const MaterialMap& materials, std::span<const std::int32_t> fixed,
                                     std::span<const std::int32_t> candidates)
    : m(std::make_unique<Impl>()) {
  if (candidates.empty()) throw InputError("probe condensation: no candidate nodes");
  m->candidates.assign(candidates.begin(), candidates.end());
  m->candidate_slot.assign(mesh.num_nodes(), -1);
  BoundaryConditions bc;
  bc.fixed.assign(fixed.begin(), fixed.end());
  for (std::size_t s = 0; s < candidates.size(); ++s) {
    const std::int32_t n = candidates[s];
    if (n < 0 || static_cast<std::size_t>(n) >= mesh.num_nodes() || m->candidate_slot[n] >= 0)
      throw InputError(fmt::format("probe condensation: candidate node {} is out of range or repeated", n));
    m->candidate_slot[n] = static_cast<std::int32_t>(s);
    bc.prescribed.push_back({n, {0.0, 0.0, 0.0}});
  }
  for (std::int32_t n : fixed)
    if (n >= 0 && static_cast<std::size_t>(n) < mesh.num_nodes() && m->candidate_slot[n] >= 0)
      throw InputError(fmt::format("probe condensation: node {} is both fixed and a probe candidate", n));
  LinearFem fem(mesh, materials);
  fem.set_boundary_conditions(bc);
  auto& impl = *fem.m;
  impl.factor();
  const auto dofs = static_cast<Eigen::Index>(3 * mesh.num_nodes());
  const auto columns = static_cast<Eigen::Index>(3 * candidates.size());
  m->response.resize(dofs, columns);
  m->reaction.resize(columns, columns);
  for (Eigen::Index c = 0; c < columns; ++c) {
    auto prescribed = impl.loads.prescribed;
    prescribed[3 * candidates[c / 3] + c % 3] = 1.0;
    const Eigen::VectorXd u = impl.solver.solve(impl.assembly.right_hand_side(prescribed, Eigen::VectorXd::Zero(dofs)));
    m->response.col(c) = u;
    const Eigen::VectorXd f = impl.assembly.multiply(u);
    for (Eigen::Index r = 0; r < columns; ++r) m->reaction(r, c) = f[3 * candidates[r / 3] + r % 3];
  }
}

ProbeCondensation::~ProbeCondensation() = default;

std::span<const std::int32_t> ProbeCondensation::candidates() const { return m->candidates; }

void ProbeCondensation::displacements(std::span<const PrescribedDisplacement> contact,
                                      std::span<const std::int32_t> nodes, std::span<Vec3> u) const {
  const auto columns = static_cast<Eigen::Index>(3 * m->candidates.size());
  Eigen::VectorXd driven = Eigen::VectorXd::Zero(columns);
  std::vector<bool> in_contact(m->candidates.size(), false);
  for (const PrescribedDisplacement& p : contact) {
    const std::int32_t slot = p.node >= 0 && static_cast<std::size_t>(p.node) < m->candidate_slot.size()
                                  ? m->candidate_slot[p.node] : -1;
    if (slot < 0) throw InputError(fmt::format("probe condensation: node {} is not a probe candidate", p.node));
    if (!p.u[0] || !p.u[1] || !p.u[2])
      throw InputError(fmt::format("probe condensation: contact node {} needs all three components", p.node));
    driven.segment<3>(3 * slot) = Vec3(*p.u[0], *p.u[1], *p.u[2]);
    in_contact[slot] = true;
  }
  // Candidates out of contact carry no force: solve the reaction block for their displacement.
  std::vector<Eigen::Index> free;
  for (std::size_t s = 0; s < in_contact.size(); ++s)
    if (!in_contact[s])
      for (int a = 0; a < 3; ++a) free.push_back(static_cast<Eigen::Index>(3 * s + a));
  if (!free.empty()) {
    const auto nf = static_cast<Eigen::Index>(free.size());
    Eigen::MatrixXd rff(nf, nf);
    Eigen::VectorXd rhs = -m->reaction(free, Eigen::all) * driven;
    for (Eigen::Index i = 0; i < nf; ++i)
      for (Eigen::Index j = 0; j < nf; ++j) rff(i, j) = m->reaction(free[i], free[j]);
    const Eigen::VectorXd solved = rff.ldlt().solve(rhs);
    for (Eigen::Index i = 0; i < nf; ++i) driven[free[i]] = solved[i];
  }
  const bool all = nodes.empty();
  const std::size_t count = all ? m->candidate_slot.size() : nodes.size();
  if (u.size() != count)
    throw InputError(fmt::format("probe condensation: output holds {} vectors for {} nodes", u.size(), count));
  for (std::size_t k = 0; k < count; ++k) {
    if (!all && (nodes[k] < 0 || static_cast<std::size_t>(nodes[k]) >= m->candidate_slot.size()))
      throw InputError(fmt::format("probe condensation: node {} is out of range", nodes[k]));
    const auto n = static_cast<Eigen::Index>(all ? k : static_cast<std::size_t>(nodes[k]));
    u[k] = m->response.middleRows<3>(3 * n) * driven;
  }
}

}  // namespace warpslice
