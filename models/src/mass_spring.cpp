#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include "elasticity.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/models/fem.hpp"

namespace warpslice {

using namespace models_detail;

struct MassSpring::Impl {
  struct Spring {
    std::int32_t a, b;
    double rest_length, stiffness;
  };
  std::vector<Spring> springs;
  SparseMatrix pattern;  // lower triangle over 3N, one 3 x 3 block per spring end pair
  std::vector<std::array<std::int32_t, 36>> slots;  // per spring: value index of each (aa, bb, ab, ba) entry or -1
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> solver;
  bool analyzed = false;
  std::vector<std::optional<double>> prescribed;
  Eigen::VectorXd forces;
  NewtonOptions options;

  Impl(const Mesh& mesh, const MaterialMap& materials, NewtonOptions o) : options(o) {
    materials.validate(mesh, "materials");
    // k = sum over the elements around an edge of E_e V_e / L0^2.
    std::vector<double> weight(mesh.edges().size(), 0.0);
    const auto edges = mesh.edges();
    const auto x = mesh.rest_nodes();
    for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
      const Mesh::Tet& t = mesh.tets()[e];
      const double ev = materials.of(e).youngs_modulus * Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) / 6.0;
      for (const auto& local : Tet4::kEdges) {
        const std::array<std::int32_t, 2> key{std::min(t[local[0]], t[local[1]]), std::max(t[local[0]], t[local[1]])};
        const auto at = std::lower_bound(edges.begin(), edges.end(), key) - edges.begin();
        weight[at] += ev;
      }
    }
    for (std::size_t s = 0; s < edges.size(); ++s) {
      const double length = (x[edges[s][0]] - x[edges[s][1]]).norm();
      springs.push_back({edges[s][0], edges[s][1], length, weight[s] / (length * length)});
    }
    const auto n = static_cast<Eigen::Index>(3 * mesh.num_nodes());
    std::vector<Eigen::Triplet<double>> entries;
    for (Eigen::Index d = 0; d < n; ++d) entries.emplace_back(d, d, 0.0);
    auto each_entry = [](const Spring& s, auto&& visit) {
      const std::int32_t ends[2] = {s.a, s.b};
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) visit(9 * (2 * i + j) + 3 * r + c, 3 * ends[i] + r, 3 * ends[j] + c, i == j ? 1.0 : -1.0, r, c);
    };
    for (const Spring& s : springs)
      each_entry(s, [&](int, int row, int col, double, int, int) {
        if (row >= col) entries.emplace_back(row, col, 0.0);
      });
    pattern.resize(n, n);
    pattern.setFromTriplets(entries.begin(), entries.end());
    pattern.makeCompressed();
    slots.resize(springs.size());
    for (std::size_t k = 0; k < springs.size(); ++k)
      each_entry(springs[k], [&](int slot, int row, int col, double, int, int) {
        if (row < col) {
          slots[k][slot] = -1;
          return;
        }
        const int* inner = pattern.innerIndexPtr();
        const int* at = std::lower_bound(inner + pattern.outerIndexPtr()[col], inner + pattern.outerIndexPtr()[col + 1], row);
        slots[k][slot] = static_cast<std::int32_t>(at - inner);
      });
    prescribed.assign(3 * mesh.num_nodes(), std::nullopt);
    forces = Eigen::VectorXd::Zero(n);
  }

  // Energy, gradient and (if asked) the PSD-projected Hessian at positions rest + u.
  double evaluate(const Mesh& mesh, const Eigen::VectorXd& u, Eigen::VectorXd& gradient, bool hessian) {
    const auto rest = mesh.rest_nodes();
    gradient = -forces;
    double energy = -forces.dot(u);
    if (hessian) std::fill(pattern.valuePtr(), pattern.valuePtr() + pattern.nonZeros(), 0.0);
    for (std::size_t k = 0; k < springs.size(); ++k) {
      const Spring& s = springs[k];
      const Vec3 d = (rest[s.b] + u.segment<3>(3 * s.b)) - (rest[s.a] + u.segment<3>(3 * s.a));
      const double length = d.norm();
      const double stretch = length - s.rest_length;
      energy += 0.5 * s.stiffness * stretch * stretch;
      const Vec3 dir = length > 0.0 ? Vec3(d / length) : Vec3::UnitX();
      const Vec3 f = s.stiffness * stretch * dir;
      gradient.segment<3>(3 * s.b) += f;
      gradient.segment<3>(3 * s.a) -= f;
      if (!hessian) continue;
      // k [n n^T + max(0, 1 - L0/l) (I - n n^T)]: the compressed spring's negative transverse
      // stiffness is dropped, so Newton steps always descend.
      const double transverse = length > 0.0 ? std::max(0.0, 1.0 - s.rest_length / length) : 0.0;
      const Eigen::Matrix3d block =
          s.stiffness * (dir * dir.transpose() + transverse * (Eigen::Matrix3d::Identity() - dir * dir.transpose()));
      double* values = pattern.valuePtr();
      for (int pair = 0; pair < 4; ++pair) {
        const double sign = (pair == 0 || pair == 3) ? 1.0 : -1.0;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            const std::int32_t slot = slots[k][9 * pair + 3 * r + c];
            if (slot >= 0) values[slot] += sign * block(r, c);
          }
      }
    }
    return energy;
  }
};

MassSpring::MassSpring(const Mesh& mesh, MaterialMap materials, NewtonOptions options)
    : DeformationSource(mesh), m(std::make_unique<Impl>(mesh, materials, options)) {}
MassSpring::~MassSpring() = default;

void MassSpring::set_boundary_conditions(const BoundaryConditions& bc) {
  auto prescribed = prescribed_dofs(bc, m_mesh.num_nodes(), "mass-spring");
  m->forces = force_vector(bc, m_mesh.num_nodes());
  m->prescribed = std::move(prescribed);
}

SolveReport MassSpring::solve() {
  const auto start = std::chrono::steady_clock::now();
  SolveReport report;
  Eigen::VectorXd u = flatten(m_u);
  for (Eigen::Index d = 0; d < u.size(); ++d)
    if (m->prescribed[d]) u[d] = *m->prescribed[d];
  Eigen::VectorXd gradient;
  double energy = m->evaluate(m_mesh, u, gradient, true);
  auto scale_of = [&](const Eigen::VectorXd& g) {
    double reactions = 0.0;
    for (Eigen::Index d = 0; d < g.size(); ++d)
      if (m->prescribed[d]) reactions = std::max(reactions, std::abs(g[d] + m->forces[d]));
    return std::max({m->forces.cwiseAbs().maxCoeff(), reactions, 1e-300});
  };
  double norm = free_norm(gradient, m->prescribed);
  double scale = scale_of(gradient);
  while (norm > m->options.tolerance * scale) {
    if (report.iterations >= m->options.max_iterations) {
      report.converged = false;
      report.message = fmt::format("no convergence in {} iterations (imbalance {:.3g} of the load scale)",
                                   report.iterations, norm / scale);
      break;
    }
    ++report.iterations;
    SparseMatrix k = m->pattern;
    for (Eigen::Index col = 0; col < k.outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(k, col); it; ++it)
        if (m->prescribed[it.row()] || m->prescribed[col]) it.valueRef() = it.row() == col ? 1.0 : 0.0;
    if (!m->analyzed) m->solver.analyzePattern(k);
    m->analyzed = true;
    m->solver.factorize(k);
    Eigen::VectorXd rhs = -gradient;
    for (Eigen::Index d = 0; d < rhs.size(); ++d)
      if (m->prescribed[d]) rhs[d] = 0.0;
    const Eigen::VectorXd step = m->solver.solve(rhs);
    if (m->solver.info() != Eigen::Success || !step.allFinite()) {
      report.converged = false;
      report.message = "the spring stiffness could not be factored (too few constraints?)";
      break;
    }
    // Armijo backtracking on the energy.
    const double slope = gradient.dot(step);
    double alpha = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 30 && !accepted; ++halving, alpha *= 0.5) {
      const Eigen::VectorXd trial = u + alpha * step;
      Eigen::VectorXd trial_gradient;
      const double trial_energy = m->evaluate(m_mesh, trial, trial_gradient, false);
      if (trial_energy <= energy + 1e-4 * alpha * slope) {
        u = trial, energy = trial_energy, gradient = trial_gradient;
        accepted = true;
      }
    }
    if (!accepted) {
      // At the energy's floor in floating point: accept if the imbalance is already small.
      report.converged = norm <= 1e-6 * scale;
      if (!report.converged) report.message = "the line search found no step that lowers the energy";
      break;
    }
    m->evaluate(m_mesh, u, gradient, true);
    norm = free_norm(gradient, m->prescribed);
    scale = scale_of(gradient);
  }
  report.residual = norm / scale;
  if (report.converged) unflatten(u, m_u);
  report.seconds = seconds_since(start);
  return report;
}

}  // namespace warpslice
