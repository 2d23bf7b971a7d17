#include <algorithm>

#include <fmt/format.h>

#include "elasticity.hpp"
#include "tangent_factorization.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/models/fem.hpp"

namespace warpslice {

using namespace models_detail;

struct LinearFem::Impl {
  StiffnessAssembly assembly;
  TangentFactorization factorization;
  Loads loads;

  Impl(const Mesh& mesh, const MaterialMap& materials, VolumetricIntegration integration)
      : assembly(mesh), loads(mesh.num_nodes()) {
    materials.validate(mesh, "materials");
    assembly.assemble([&](std::size_t e) { return element_stiffness(mesh, e, materials.of(e), integration); });
  }

  // x with x_c = 0 and K_ff x_f = r_f for the current constraints: the kept factorization while
  // it can (the same or more constrained components), a new one otherwise. False: singular.
  template <class Dense>
  bool solve_free(const Dense& r, Dense& x) {
    const std::vector<bool> constrained = constrained_components(loads.prescribed);
    return factorization.solve(r, constrained, x) ||
           (factorization.factor(assembly.matrix(), constrained) && factorization.solve(r, constrained, x));
  }
};

LinearFem::LinearFem(const Mesh& mesh, MaterialMap materials, VolumetricIntegration integration)
    : DeformationSource(mesh), m(std::make_unique<Impl>(mesh, materials, integration)) {}
LinearFem::~LinearFem() = default;

void LinearFem::set_boundary_conditions(const BoundaryConditions& bc) { m->loads.set(bc, m_mesh.num_nodes(), "linear FEM"); }

SolveReport LinearFem::solve() {
  const auto start = std::chrono::steady_clock::now();
  SolveReport report;
  report.iterations = 1;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(m->loads.forces.size());
  for (Eigen::Index d = 0; d < u.size(); ++d)
    if (m->loads.prescribed[d]) u[d] = *m->loads.prescribed[d];
  Eigen::VectorXd free_part;
  // Without enough constraints the free block is singular (rigid motions): the factorization
  // then shows a zero or negative pivot for an SPD-expected system.
  const bool factored = m->solve_free(Eigen::VectorXd(m->loads.forces - m->assembly.multiply(u)), free_part);
  if (factored) u += free_part;
  const Eigen::VectorXd internal = m->assembly.multiply(u);
  const Eigen::VectorXd residual = m->loads.forces - internal;
  const double scale = std::max({m->loads.forces.cwiseAbs().maxCoeff(), internal.cwiseAbs().maxCoeff(), 1e-300});
  report.residual = free_norm(residual, m->loads.prescribed) / scale;
  report.converged = factored && u.allFinite() && report.residual < 1e-6;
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
                                     std::span<const std::int32_t> candidates, VolumetricIntegration integration)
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
  LinearFem fem(mesh, materials, integration);
  fem.set_boundary_conditions(bc);
  auto& impl = *fem.m;
  const auto dofs = static_cast<Eigen::Index>(3 * mesh.num_nodes());
  const auto columns = static_cast<Eigen::Index>(3 * candidates.size());
  std::vector<Eigen::Index> driven(static_cast<std::size_t>(columns));
  for (Eigen::Index c = 0; c < columns; ++c) driven[c] = 3 * candidates[c / 3] + c % 3;
  // Response to a unit displacement of candidate component c: e_c plus the free nodes' answer to
  // the force -K e_c; blocked solves of up to kBlock columns keep the temporaries small.
  constexpr Eigen::Index kBlock = 256;
  const SparseMatrix k = impl.assembly.matrix().selfadjointView<Eigen::Lower>();
  m->response.resize(dofs, columns);
  m->reaction.resize(columns, columns);
  for (Eigen::Index first = 0; first < columns; first += kBlock) {
    const Eigen::Index count = std::min(kBlock, columns - first);
    Eigen::MatrixXd loads = Eigen::MatrixXd::Zero(dofs, count), block;
    for (Eigen::Index c = 0; c < count; ++c)
      for (SparseMatrix::InnerIterator it(k, driven[first + c]); it; ++it) loads(it.row(), c) = -it.value();
    if (!impl.solve_free(loads, block))
      throw InputError("probe condensation: the stiffness matrix could not be factored (fix enough nodes)");
    for (Eigen::Index c = 0; c < count; ++c) block(driven[first + c], c) = 1.0;
    m->reaction.middleCols(first, count) = (k * block)(driven, Eigen::all);
    m->response.middleCols(first, count) = block;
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
