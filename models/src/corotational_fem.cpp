#include "newton.hpp"
#include "warpslice/core/parallel.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/models/polar_rotation.hpp"

namespace warpslice {

using namespace models_detail;

struct CorotationalFem::Impl {
  const Mesh& mesh;
  ElasticElements elements;
  StiffnessAssembly assembly;
  NewtonSolver<Impl> solver;
  Loads loads;
  std::vector<Eigen::Matrix3d> rotations, trial_rotations;  // at last_u; at the last evaluation
  std::vector<ElementVector> element_force;
  std::vector<double> element_energy;
  Eigen::VectorXd last_u;

  Impl(const Mesh& m, const MaterialMap& materials, NewtonOptions options)
      : mesh(m), elements(m, materials), assembly(m), solver(options, floor_of(m, elements)), loads(m.num_nodes()),
        rotations(m.num_elements()), trial_rotations(m.num_elements()), element_force(m.num_elements()),
        element_energy(m.num_elements()), last_u(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * m.num_nodes()))) {}

  static double floor_of(const Mesh& m, const ElasticElements& elements) {
    double stiffest = 0.0;
    for (const ElementMatrix& k : elements.stiffness) stiffest = std::max(stiffest, k.diagonal().maxCoeff());
    return force_floor(m, stiffest);
  }

  // Energy sum 1/2 y^T K y with y = R^T x - X per element, minus the work of the loads. The
  // elements are evaluated in parallel into per-element buffers and summed in element order, so
  // the result does not depend on the thread count.
  double evaluate(const Eigen::VectorXd& u, const Eigen::VectorXd& f, Eigen::VectorXd* gradient) {
    const auto rest = mesh.rest_nodes();
    const auto count = static_cast<std::int64_t>(mesh.num_elements());
    parallel_for(count, 0, 256, [&](std::int64_t begin, std::int64_t end) {
      for (auto e = static_cast<std::size_t>(begin); e < static_cast<std::size_t>(end); ++e) {
        const Mesh::Tet& t = mesh.tets()[e];
        Vec3 x[4];
        for (int k = 0; k < 4; ++k) x[k] = rest[t[k]] + u.segment<3>(3 * t[k]);
        Eigen::Matrix3d ds;
        ds << x[1] - x[0], x[2] - x[0], x[3] - x[0];
        const Eigen::Matrix3d r = polar_rotation(ds * elements.rest_inverse[e]);
        ElementVector y;
        for (int k = 0; k < 4; ++k) y.segment<3>(3 * k) = r.transpose() * x[k] - rest[t[k]];
        const ElementVector ky = elements.stiffness[e] * y;
        element_energy[e] = 0.5 * y.dot(ky);
        trial_rotations[e] = r;
        for (int k = 0; k < 4; ++k) element_force[e].segment<3>(3 * k) = r * ky.segment<3>(3 * k);
      }
    });
    double energy = -f.dot(u);
    for (double w : element_energy) energy += w;
    if (!gradient) return energy;
    *gradient = -f;
    last_u = u;
    rotations.swap(trial_rotations);
    for (std::size_t e = 0; e < mesh.num_elements(); ++e)
      for (int k = 0; k < 4; ++k) gradient->segment<3>(3 * mesh.tets()[e][k]) += element_force[e].segment<3>(3 * k);
    return energy;
  }

  // The exact Hessian of the element energy, or with `positive` (and wherever the rotation's
  // derivative is undefined) R K R^T, positive semi-definite by construction.
  const SparseMatrix& tangent(bool positive) {
    assembly.assemble([&](std::size_t e) { return element_tangent(e, positive); });
    return assembly.matrix();
  }

  ElementMatrix element_tangent(std::size_t e, bool positive) const {
    const Eigen::Matrix3d& r = rotations[e];
    ElementMatrix rotation = ElementMatrix::Zero();
    for (int k = 0; k < 4; ++k) rotation.block<3, 3>(3 * k, 3 * k) = r;
    const ElementMatrix& k = elements.stiffness[e];
    ElementMatrix h = rotation * k * rotation.transpose();
    if (positive) return h;
    // dR = R [w]x with (tr(S) I - S) w = axial(R^T dF - dF^T R), S = R^T F (symmetric).
    const Mesh::Tet& t = mesh.tets()[e];
    const auto rest = mesh.rest_nodes();
    Vec3 x[4];
    for (int n = 0; n < 4; ++n) x[n] = rest[t[n]] + last_u.segment<3>(3 * t[n]);
    Eigen::Matrix3d ds;
    ds << x[1] - x[0], x[2] - x[0], x[3] - x[0];
    const Eigen::Matrix3d& dm_inverse = elements.rest_inverse[e];
    const Eigen::Matrix3d s = r.transpose() * ds * dm_inverse;
    const Eigen::Matrix3d g = s.trace() * Eigen::Matrix3d::Identity() - 0.5 * (s + s.transpose());
    const double det = g.determinant();
    if (!(std::abs(det) > 1e-10 * std::pow(g.norm(), 3))) return h;
    const Eigen::Matrix3d g_inverse = g.inverse();
    ElementVector xe, y;
    for (int n = 0; n < 4; ++n) xe.segment<3>(3 * n) = x[n], y.segment<3>(3 * n) = r.transpose() * x[n] - rest[t[n]];
    const ElementVector ky = k * y;
    for (int j = 0; j < 12; ++j) {
      const int node = j / 3, axis = j % 3;
      Eigen::Matrix3d d_ds = Eigen::Matrix3d::Zero();
      if (node == 0) d_ds.row(axis).setConstant(-1.0);
      else d_ds(axis, node - 1) = 1.0;
      const Eigen::Matrix3d df = d_ds * dm_inverse;
      const Eigen::Matrix3d a = r.transpose() * df - df.transpose() * r;
      const Vec3 w = g_inverse * Vec3(a(2, 1), a(0, 2), a(1, 0));
      Eigen::Matrix3d cross;
      cross << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
      const Eigen::Matrix3d dr = r * cross;
      ElementVector column = ElementVector::Zero(), dy;
      for (int n = 0; n < 4; ++n) {
        column.segment<3>(3 * n) += dr * ky.segment<3>(3 * n);
        dy.segment<3>(3 * n) = dr.transpose() * xe.segment<3>(3 * n);
      }
      const ElementVector kdy = k * dy;
      for (int n = 0; n < 4; ++n) column.segment<3>(3 * n) += r * kdy.segment<3>(3 * n);
      h.col(j) += column;
    }
    return ElementMatrix(0.5 * (h + h.transpose()));
  }
};

CorotationalFem::CorotationalFem(const Mesh& mesh, MaterialMap materials, NewtonOptions options)
    : DeformationSource(mesh), m(std::make_unique<Impl>(mesh, materials, options)) {}
CorotationalFem::~CorotationalFem() = default;

void CorotationalFem::set_boundary_conditions(const BoundaryConditions& bc) { m->loads.set(bc, m_mesh.num_nodes(), "corotational FEM"); }

SolveReport CorotationalFem::solve() { return solve_quasi_static(m->solver, *m, m->loads, m_u); }

}  // namespace warpslice
