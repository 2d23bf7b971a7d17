#include <algorithm>

#include <fmt/format.h>

#include "elasticity.hpp"
#include "tangent_factorization.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/models/linear_fem.hpp"
#include "warpslice/models/probe_condensation.hpp"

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

void LinearFem::set_boundary_conditions(const BoundaryConditions& bc) {
  m->loads.set(bc, m_mesh.num_nodes(), "linear FEM");
}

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
  // compliance(3 * node + a, 3 * slot + b): displacement component a of node under a unit force
  // on component b of candidate `slot`, with only the fixed nodes held. A frame then needs the
  // block of the candidates in contact only, however many candidates there are: the others are
  // free and carry no force, which a compliance basis states by leaving their columns out.
  Eigen::MatrixXd compliance;
  std::vector<bool> fixed;  // per node: held when the basis was formed
};

ProbeCondensation::ProbeCondensation(const Mesh& mesh, const MaterialMap& materials,
                                     std::span<const std::int32_t> fixed, std::span<const std::int32_t> candidates,
                                     VolumetricIntegration integration)
    : DeformationSource(mesh), m(std::make_unique<Impl>()) {
  if (candidates.empty()) throw InputError("probe condensation: no candidate nodes");
  m->candidates.assign(candidates.begin(), candidates.end());
  m->candidate_slot.assign(mesh.num_nodes(), -1);
  for (std::size_t s = 0; s < candidates.size(); ++s) {
    const std::int32_t n = candidates[s];
    if (n < 0 || static_cast<std::size_t>(n) >= mesh.num_nodes() || m->candidate_slot[n] >= 0)
      throw InputError(fmt::format("probe condensation: candidate node {} is out of range or repeated", n));
    m->candidate_slot[n] = static_cast<std::int32_t>(s);
  }
  for (std::int32_t n : fixed)
    if (n >= 0 && static_cast<std::size_t>(n) < mesh.num_nodes() && m->candidate_slot[n] >= 0)
      throw InputError(fmt::format("probe condensation: node {} is both fixed and a probe candidate", n));
  BoundaryConditions bc;
  bc.fixed.assign(fixed.begin(), fixed.end());
  m->fixed.assign(mesh.num_nodes(), false);
  for (std::int32_t n : fixed)
    if (n >= 0 && static_cast<std::size_t>(n) < mesh.num_nodes()) m->fixed[static_cast<std::size_t>(n)] = true;
  LinearFem fem(mesh, materials, integration);
  fem.set_boundary_conditions(bc);
  auto& impl = *fem.m;
  const auto dofs = static_cast<Eigen::Index>(3 * mesh.num_nodes());
  const auto columns = static_cast<Eigen::Index>(3 * candidates.size());
  // Blocked solves of up to kBlock unit loads keep the temporaries small.
  constexpr Eigen::Index kBlock = 256;
  m->compliance.resize(dofs, columns);
  for (Eigen::Index first = 0; first < columns; first += kBlock) {
    const Eigen::Index count = std::min(kBlock, columns - first);
    Eigen::MatrixXd loads = Eigen::MatrixXd::Zero(dofs, count), block;
    for (Eigen::Index c = 0; c < count; ++c) loads(3 * candidates[(first + c) / 3] + (first + c) % 3, c) = 1.0;
    if (!impl.solve_free(loads, block) || !block.allFinite())
      throw InputError("probe condensation: the stiffness matrix could not be factored (fix enough nodes)");
    m->compliance.middleCols(first, count) = block;
  }
}

ProbeCondensation::~ProbeCondensation() = default;

std::span<const std::int32_t> ProbeCondensation::candidates() const { return m->candidates; }

void ProbeCondensation::set_boundary_conditions(const BoundaryConditions& bc) {
  const std::string source = "condensed-linear";
  bc.validate(m_mesh.num_nodes(), source);
  // The basis holds exactly the nodes it was condensed with: fewer would be other conditions.
  std::vector<bool> fixed(m_mesh.num_nodes(), false);
  for (std::int32_t n : bc.fixed) fixed[static_cast<std::size_t>(n)] = true;
  for (std::size_t n = 0; n < fixed.size(); ++n)
    if (fixed[n] != m->fixed[n])
      throw InputError(
          fmt::format("{}: node {} is {}fixed, but the model was condensed with it {}; condense again "
                      "with these fixed nodes, or use linear",
                      source, n, fixed[n] ? "" : "not ", fixed[n] ? "free" : "held"));
  if (!bc.forces.empty())
    throw InputError(
        fmt::format("{}: {} nodal forces given; the condensed model takes the probe's prescribed "
                    "displacements only (use linear for loads)",
                    source, bc.forces.size()));
  std::vector<bool> seen(m->candidates.size(), false);
  for (const PrescribedDisplacement& p : bc.prescribed) {
    const std::int32_t slot = m->candidate_slot[static_cast<std::size_t>(p.node)];
    if (slot >= 0 && seen[static_cast<std::size_t>(slot)])
      throw InputError(fmt::format("{}: node {} is prescribed twice", source, p.node));
    if (slot >= 0) seen[static_cast<std::size_t>(slot)] = true;
    if (slot < 0)
      throw InputError(
          fmt::format("{}: node {} is prescribed but is not one of the {} probe candidates the model "
                      "was condensed for",
                      source, p.node, m->candidates.size()));
    if (!p.u[0] || !p.u[1] || !p.u[2])
      throw InputError(fmt::format("{}: prescribed node {} needs all three components", source, p.node));
  }
  m_contact = bc.prescribed;
}

SolveReport ProbeCondensation::solve() {
  const auto start = std::chrono::steady_clock::now();
  displacements(m_contact, {}, m_u);
  SolveReport report;
  report.seconds = seconds_since(start);
  return report;
}

void ProbeCondensation::displacements(std::span<const PrescribedDisplacement> contact,
                                      std::span<const std::int32_t> nodes, std::span<Vec3> u) const {
  const bool all = nodes.empty();
  const std::size_t count = all ? m->candidate_slot.size() : nodes.size();
  if (u.size() != count)
    throw InputError(fmt::format("probe condensation: output holds {} vectors for {} nodes", u.size(), count));
  // The contact's rows and columns of the compliance, and its prescribed displacements.
  std::vector<Eigen::Index> rows, columns;
  Eigen::VectorXd driven(static_cast<Eigen::Index>(3 * contact.size()));
  std::vector<bool> seen(m->candidates.size(), false);
  for (const PrescribedDisplacement& p : contact) {
    const std::int32_t slot =
        p.node >= 0 && static_cast<std::size_t>(p.node) < m->candidate_slot.size() ? m->candidate_slot[p.node] : -1;
    if (slot < 0) throw InputError(fmt::format("probe condensation: node {} is not a probe candidate", p.node));
    if (!p.u[0] || !p.u[1] || !p.u[2])
      throw InputError(fmt::format("probe condensation: contact node {} needs all three components", p.node));
    if (seen[slot]) throw InputError(fmt::format("probe condensation: contact node {} is given twice", p.node));
    seen[slot] = true;
    for (int a = 0; a < 3; ++a) {
      driven[static_cast<Eigen::Index>(rows.size())] = *p.u[a];
      rows.push_back(3 * static_cast<Eigen::Index>(p.node) + a);
      columns.push_back(3 * static_cast<Eigen::Index>(slot) + a);
    }
  }
  // The contact forces that produce the prescribed displacements: G_cc f = d (G_cc is positive
  // definite: a block of the inverse of a positive definite stiffness).
  Eigen::VectorXd force;
  if (!contact.empty()) {
    const Eigen::MatrixXd g = m->compliance(rows, columns);
    force = g.ldlt().solve(driven);
  }
  for (std::size_t k = 0; k < count; ++k)
    if (!all && (nodes[k] < 0 || static_cast<std::size_t>(nodes[k]) >= m->candidate_slot.size()))
      throw InputError(fmt::format("probe condensation: node {} is out of range", nodes[k]));
  if (contact.empty()) {
    std::fill(u.begin(), u.end(), Vec3::Zero());
  } else if (all) {
    const Eigen::VectorXd everywhere = m->compliance(Eigen::all, columns) * force;
    for (std::size_t k = 0; k < count; ++k) u[k] = everywhere.segment<3>(static_cast<Eigen::Index>(3 * k));
  } else {
    for (std::size_t k = 0; k < count; ++k)
      u[k] = m->compliance(Eigen::seqN(3 * static_cast<Eigen::Index>(nodes[k]), 3), columns) * force;
  }
}

}  // namespace warpslice
