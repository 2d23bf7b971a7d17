#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include "elasticity.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/models/fem.hpp"

namespace warpslice {

using namespace models_detail;

namespace {

// The rotation of F's polar decomposition; for det F <= 0 (inverted or flat) the weakest axis is
// flipped, so R is always a proper rotation and the element is pushed back, not mirrored.
Eigen::Matrix3d rotation_of(const Eigen::Matrix3d& f) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(f, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  if ((u * v.transpose()).determinant() < 0.0) u.col(2) = -u.col(2);
  return u * v.transpose();
}

}  // namespace

struct CorotationalFem::Impl {
  ElasticElements elements;
  StiffnessAssembly assembly;
  Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower> solver;
  bool analyzed = false;
  std::vector<std::optional<double>> prescribed;
  Eigen::VectorXd forces;
  NewtonOptions options;
  std::vector<Eigen::Matrix3d> rotations;

  Impl(const Mesh& mesh, const MaterialMap& materials, NewtonOptions o)
      : elements(mesh, materials), assembly(mesh), options(o), rotations(mesh.num_elements()) {
    prescribed.assign(3 * mesh.num_nodes(), std::nullopt);
    forces = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * mesh.num_nodes()));
  }

  // Element rotations at positions x, then the internal force sum R K (R^T x - X).
  Eigen::VectorXd internal_forces(const Mesh& mesh, const Eigen::VectorXd& u) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(u.size());
    const auto rest = mesh.rest_nodes();
    for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
      const Mesh::Tet& t = mesh.tets()[e];
      Vec3 x[4];
      for (int k = 0; k < 4; ++k) x[k] = rest[t[k]] + u.segment<3>(3 * t[k]);
      Eigen::Matrix3d ds;
      ds << x[1] - x[0], x[2] - x[0], x[3] - x[0];
      const Eigen::Matrix3d r = rotation_of(ds * elements.rest_inverse[e]);
      rotations[e] = r;
      ElementVector local;
      for (int k = 0; k < 4; ++k) local.segment<3>(3 * k) = r.transpose() * x[k] - rest[t[k]];
      const ElementVector fl = elements.stiffness[e] * local;
      for (int k = 0; k < 4; ++k) f.segment<3>(3 * t[k]) += r * fl.segment<3>(3 * k);
    }
    return f;
  }

  void tangent() {
    assembly.assemble([&](std::size_t e) {
      ElementMatrix rotation = ElementMatrix::Zero();
      for (int k = 0; k < 4; ++k) rotation.block<3, 3>(3 * k, 3 * k) = rotations[e];
      return ElementMatrix(rotation * elements.stiffness[e] * rotation.transpose());
    });
    const SparseMatrix& k = assembly.constrained(prescribed);
    if (!analyzed) solver.analyzePattern(k);
    analyzed = true;
    solver.factorize(k);
  }
};

CorotationalFem::CorotationalFem(const Mesh& mesh, MaterialMap materials, NewtonOptions options)
    : DeformationSource(mesh), m(std::make_unique<Impl>(mesh, materials, options)) {}
CorotationalFem::~CorotationalFem() = default;

void CorotationalFem::set_boundary_conditions(const BoundaryConditions& bc) {
  auto prescribed = prescribed_dofs(bc, m_mesh.num_nodes(), "corotational FEM");
  m->forces = force_vector(bc, m_mesh.num_nodes());
  m->prescribed = std::move(prescribed);
}

SolveReport CorotationalFem::solve() {
  const auto start = std::chrono::steady_clock::now();
  SolveReport report;
  // Warm start: the last solution, with the prescribed components moved to their new values.
  Eigen::VectorXd u = flatten(m_u);
  for (Eigen::Index d = 0; d < u.size(); ++d)
    if (m->prescribed[d]) u[d] = *m->prescribed[d];
  auto imbalance = [&](const Eigen::VectorXd& f_int, double& scale) {
    Eigen::VectorXd r = m->forces - f_int;
    double reactions = 0.0;
    for (Eigen::Index d = 0; d < r.size(); ++d)
      if (m->prescribed[d]) reactions = std::max(reactions, std::abs(f_int[d])), r[d] = 0.0;
    scale = std::max({m->forces.cwiseAbs().maxCoeff(), reactions, 1e-300});
    return r;
  };
  double scale = 0.0;
  Eigen::VectorXd r = imbalance(m->internal_forces(m_mesh, u), scale);
  double norm = r.cwiseAbs().maxCoeff();
  while (norm > m->options.tolerance * scale) {
    if (report.iterations >= m->options.max_iterations) {
      report.converged = false;
      report.message = fmt::format("no convergence in {} iterations (imbalance {:.3g} of the load scale)",
                                   report.iterations, norm / scale);
      break;
    }
    ++report.iterations;
    m->tangent();  // at the rotations of the current iterate
    if (m->solver.info() != Eigen::Success) {
      report.converged = false;
      report.message = "the tangent stiffness could not be factored (too few constraints?)";
      break;
    }
    const Eigen::VectorXd step = m->solver.solve(r);
    // Backtracking: never accept a step that increases the imbalance.
    double alpha = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 12 && !accepted; ++halving, alpha *= 0.5) {
      const Eigen::VectorXd trial = u + alpha * step;
      double trial_scale = 0.0;
      const Eigen::VectorXd trial_r = imbalance(m->internal_forces(m_mesh, trial), trial_scale);
      const double trial_norm = trial_r.cwiseAbs().maxCoeff();
      if (trial.allFinite() && trial_norm < norm) {
        u = trial, r = trial_r, norm = trial_norm, scale = trial_scale;
        accepted = true;
      }
    }
    if (!accepted) {
      report.converged = false;
      report.message = fmt::format("the line search found no step that lowers the imbalance ({:.3g} of the load scale)",
                                   norm / scale);
      break;
    }
  }
  report.residual = norm / scale;
  if (report.converged) unflatten(u, m_u);
  report.seconds = seconds_since(start);
  return report;
}

}  // namespace warpslice
