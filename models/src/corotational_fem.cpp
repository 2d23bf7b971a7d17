#include "warpslice/models/corotational_fem.hpp"

#include <tuple>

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

// The elements of one type, with their mesh ids and their last evaluation.
template <class Element>
struct CorotatedGroup {
  using Corotated = CorotatedElement<Element>;
  std::vector<std::size_t> ids;
  std::vector<Corotated> elements;
  std::vector<typename Corotated::Vector> force;
  std::vector<double> energy;
};

template <class... Elements>
std::tuple<CorotatedGroup<Elements>...> groups_of(ElementList<Elements...>);
using CorotatedGroups = decltype(groups_of(ElementTypes{}));

// Every element type in one model: a mixed mesh's elements are grouped by type, each group in
// mesh order, so that each keeps its fixed-size matrices. A one-type mesh has one group, in
// element order.
class CorotationalModel final : public CorotationalFem::Impl {
 public:
  CorotationalModel(const Mesh& mesh, const MaterialMap& materials, NewtonOptions options,
                    VolumetricIntegration integration)
      : Impl(mesh.num_nodes()),
        m_mesh(mesh),
        m_groups(grouped_elements(mesh, materials, integration)),
        m_assembly(mesh),
        m_solver(options, force_floor(mesh, stiffest(m_groups))),
        m_last_u(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * mesh.num_nodes()))) {}

  SolveReport solve(std::span<Vec3> u) override { return solve_quasi_static(m_solver, *this, loads, u); }

  // Energy sum 1/2 y^T K y per element, minus the work of the loads. The elements are evaluated
  // in parallel into per-element buffers and summed in group and element order, so the result
  // does not depend on the thread count.
  double evaluate(const Eigen::VectorXd& u, const Eigen::VectorXd& f, Eigen::VectorXd* gradient) {
    for_each_group([&](auto& group) {
      const auto count = static_cast<std::int64_t>(group.elements.size());
      parallel_for(count, 0, 256, [&](std::int64_t begin, std::int64_t end) {
        for (auto k = static_cast<std::size_t>(begin); k < static_cast<std::size_t>(end); ++k) {
          const auto evaluation = group.elements[k].evaluate(deformed(group, k, u));
          group.energy[k] = evaluation.energy;
          group.force[k] = evaluation.force;
        }
      });
    });
    double energy = -f.dot(u);
    for_each_group([&](auto& group) {
      for (double w : group.energy) energy += w;
    });
    if (!gradient) return energy;
    *gradient = -f;
    m_last_u = u;
    for_each_group([&](auto& group) {
      for (std::size_t k = 0; k < group.elements.size(); ++k) {
        const auto nodes = m_mesh.element_nodes(group.ids[k]);
        for (std::size_t a = 0; a < nodes.size(); ++a)
          gradient->segment<3>(3 * nodes[a]) += group.force[k].template segment<3>(3 * static_cast<Eigen::Index>(a));
      }
    });
    return energy;
  }

  // The exact Hessian at the last evaluated state, or with `positive` R K R^T (positive
  // semi-definite by construction).
  const SparseMatrix& tangent(bool positive) {
    m_assembly.clear();
    for_each_group([&](auto& group) {
      for (std::size_t k = 0; k < group.elements.size(); ++k)
        m_assembly.add(group.ids[k], group.elements[k].tangent(deformed(group, k, m_last_u), positive));
    });
    return m_assembly.matrix();
  }

 private:
  template <class Visit>
  static void for_each_group(CorotatedGroups& groups, Visit&& visit) {
    std::apply([&](auto&... group) { (visit(group), ...); }, groups);
  }
  template <class Visit>
  void for_each_group(Visit&& visit) {
    for_each_group(m_groups, visit);
  }

  static CorotatedGroups grouped_elements(const Mesh& mesh, const MaterialMap& materials,
                                          VolumetricIntegration integration) {
    materials.validate(mesh, "materials");
    CorotatedGroups groups;
    for (std::size_t e = 0; e < mesh.num_elements(); ++e)
      visit_element(mesh.element_type(e), [&](auto element) {
        using Element = decltype(element);
        auto& group = std::get<CorotatedGroup<Element>>(groups);
        typename CorotatedElement<Element>::Nodes rest;
        const auto nodes = mesh.element_nodes(e);
        for (int k = 0; k < Element::kNumNodes; ++k) rest.col(k) = mesh.rest_nodes()[nodes[k]];
        group.ids.push_back(e);
        group.elements.emplace_back(rest, element_stiffness(mesh, e, materials.of(e), integration));
      });
    for_each_group(groups, [](auto& group) {
      group.force.resize(group.elements.size());
      group.energy.resize(group.elements.size());
    });
    return groups;
  }

  static double stiffest(CorotatedGroups& groups) {
    double stiffest = 0.0;
    for_each_group(groups, [&](auto& group) {
      for (const auto& element : group.elements)
        stiffest = std::max(stiffest, element.stiffness().diagonal().maxCoeff());
    });
    return stiffest;
  }

  template <class Group>
  auto deformed(const Group& group, std::size_t k, const Eigen::VectorXd& u) const {
    using Nodes = typename Group::Corotated::Nodes;
    const auto nodes = m_mesh.element_nodes(group.ids[k]);
    const auto rest = m_mesh.rest_nodes();
    Nodes x;
    for (int a = 0; a < Nodes::ColsAtCompileTime; ++a) x.col(a) = rest[nodes[a]] + u.segment<3>(3 * nodes[a]);
    return x;
  }

  const Mesh& m_mesh;
  CorotatedGroups m_groups;
  StiffnessAssembly m_assembly;
  NewtonSolver<CorotationalModel> m_solver;
  Eigen::VectorXd m_last_u;
};

std::unique_ptr<CorotationalFem::Impl> make_model(const Mesh& mesh, const MaterialMap& materials, NewtonOptions options,
                                                  VolumetricIntegration integration) {
  return std::make_unique<CorotationalModel>(mesh, materials, options, integration);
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
