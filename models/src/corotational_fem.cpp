#include <fmt/format.h>

#include "corotated_element.hpp"
#include "newton.hpp"
#include "warpslice/core/parallel.hpp"
#include "warpslice/elements/element_registry.hpp"

namespace warpslice {

using namespace models_detail;

struct CorotationalFem::Impl {
  Loads loads;
  explicit Impl(std::size_t num_nodes) : loads(num_nodes) {}
  virtual ~Impl() = default;
  virtual SolveReport solve(std::span<Vec3> u) = 0;
};

namespace {

template <class Element>
class CorotationalModel final : public CorotationalFem::Impl {
 public:
  using Corotated = CorotatedElement<Element>;

  CorotationalModel(const Mesh& mesh, const MaterialMap& materials, NewtonOptions options,
                    VolumetricIntegration integration)
      : Impl(mesh.num_nodes()),
        m_mesh(mesh),
        m_elements(corotated_elements(mesh, materials, integration)),
        m_assembly(mesh),
        m_solver(options, floor_of(mesh, m_elements)),
        m_element_force(mesh.num_elements()),
        m_element_energy(mesh.num_elements()),
        m_last_u(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * mesh.num_nodes()))) {}

  SolveReport solve(std::span<Vec3> u) override { return solve_quasi_static(m_solver, *this, loads, u); }

  // Energy sum 1/2 y^T K y per element, minus the work of the loads. The elements are evaluated
  // in parallel into per-element buffers and summed in element order, so the result does not
  // depend on the thread count.
  double evaluate(const Eigen::VectorXd& u, const Eigen::VectorXd& f, Eigen::VectorXd* gradient) {
    const auto count = static_cast<std::int64_t>(m_mesh.num_elements());
    parallel_for(count, 0, 256, [&](std::int64_t begin, std::int64_t end) {
      for (auto e = static_cast<std::size_t>(begin); e < static_cast<std::size_t>(end); ++e) {
        const auto evaluation = m_elements[e].evaluate(deformed(e, u));
        m_element_energy[e] = evaluation.energy;
        m_element_force[e] = evaluation.force;
      }
    });
    double energy = -f.dot(u);
    for (double w : m_element_energy) energy += w;
    if (!gradient) return energy;
    *gradient = -f;
    m_last_u = u;
    for (std::size_t e = 0; e < m_mesh.num_elements(); ++e) {
      const auto nodes = m_mesh.element_nodes(e);
      for (int k = 0; k < Corotated::kNodes; ++k)
        gradient->segment<3>(3 * nodes[k]) += m_element_force[e].template segment<3>(3 * k);
    }
    return energy;
  }

  // The exact Hessian at the last evaluated state, or with `positive` R K R^T (positive
  // semi-definite by construction).
  const SparseMatrix& tangent(bool positive) {
    m_assembly.assemble([&](std::size_t e) { return m_elements[e].tangent(deformed(e, m_last_u), positive); });
    return m_assembly.matrix();
  }

 private:
  typename Corotated::Nodes deformed(std::size_t e, const Eigen::VectorXd& u) const {
    const auto nodes = m_mesh.element_nodes(e);
    const auto rest = m_mesh.rest_nodes();
    typename Corotated::Nodes x;
    for (int k = 0; k < Corotated::kNodes; ++k) x.col(k) = rest[nodes[k]] + u.segment<3>(3 * nodes[k]);
    return x;
  }

  static std::vector<Corotated> corotated_elements(const Mesh& mesh, const MaterialMap& materials,
                                                   VolumetricIntegration integration) {
    materials.validate(mesh, "materials");
    std::vector<Corotated> elements;
    elements.reserve(mesh.num_elements());
    for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
      typename Corotated::Nodes rest;
      const auto nodes = mesh.element_nodes(e);
      for (int k = 0; k < Corotated::kNodes; ++k) rest.col(k) = mesh.rest_nodes()[nodes[k]];
      elements.emplace_back(rest, element_stiffness(mesh, e, materials.of(e), integration));
    }
    return elements;
  }

  static double floor_of(const Mesh& mesh, const std::vector<Corotated>& elements) {
    double stiffest = 0.0;
    for (const Corotated& element : elements) stiffest = std::max(stiffest, element.stiffness().diagonal().maxCoeff());
    return force_floor(mesh, stiffest);
  }

  const Mesh& m_mesh;
  std::vector<Corotated> m_elements;
  StiffnessAssembly m_assembly;
  NewtonSolver<CorotationalModel> m_solver;
  std::vector<typename Corotated::Vector> m_element_force;
  std::vector<double> m_element_energy;
  Eigen::VectorXd m_last_u;
};

std::unique_ptr<CorotationalFem::Impl> make_model(const Mesh& mesh, const MaterialMap& materials, NewtonOptions options,
                                                  VolumetricIntegration integration) {
  return visit_element(mesh.element_type(), [&](auto element) -> std::unique_ptr<CorotationalFem::Impl> {
    return std::make_unique<CorotationalModel<decltype(element)>>(mesh, materials, options, integration);
  });
}

}  // namespace

CorotationalFem::CorotationalFem(const Mesh& mesh, MaterialMap materials, NewtonOptions options,
                                 VolumetricIntegration integration)
    : DeformationSource(mesh), m(make_model(mesh, materials, options, integration)) {}
CorotationalFem::~CorotationalFem() = default;

void CorotationalFem::set_boundary_conditions(const BoundaryConditions& bc) {
  m->loads.set(bc, m_mesh.num_nodes(), "corotational FEM");
}

SolveReport CorotationalFem::solve() { return m->solve(m_u); }

}  // namespace warpslice
