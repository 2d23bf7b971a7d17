#include "elasticity.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/elements/element_registry.hpp"

namespace warpslice::models_detail {

namespace {

template <class Element>
Eigen::MatrixXd stiffness_of(const Mesh& mesh, std::size_t e, const Material& m, VolumetricIntegration integration) {
  ElementNodes<Element> x;
  const auto nodes = mesh.element_nodes(e);
  for (int k = 0; k < Element::kNumNodes; ++k) x[k] = mesh.rest_nodes()[nodes[k]];
  return linear_elastic_stiffness<Element>(x, m.lambda(), m.mu(), integration);
}

}  // namespace

Eigen::MatrixXd element_stiffness(const Mesh& mesh, std::size_t e, const Material& material,
                                  VolumetricIntegration integration) {
  return visit_element(mesh.element_type(e),
                       [&](auto element) { return stiffness_of<decltype(element)>(mesh, e, material, integration); });
}

double force_floor(const Mesh& mesh, double stiffness) {
  const auto [lo, hi] = mesh.rest_bounds();
  return std::max(1e-300, 1e-6 * (hi - lo).norm() * stiffness);
}

Eigen::VectorXd force_vector(const BoundaryConditions& bc, std::size_t num_nodes) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * num_nodes));
  for (const NodalForce& load : bc.forces) f.segment<3>(3 * load.node) += load.f;
  return f;
}

std::vector<bool> constrained_components(const std::vector<std::optional<double>>& prescribed) {
  std::vector<bool> constrained(prescribed.size());
  for (std::size_t d = 0; d < prescribed.size(); ++d) constrained[d] = prescribed[d].has_value();
  return constrained;
}

double free_norm(const Eigen::VectorXd& v, const std::vector<std::optional<double>>& prescribed) {
  double worst = 0.0;
  for (Eigen::Index d = 0; d < v.size(); ++d)
    if (!prescribed[d]) worst = std::max(worst, std::abs(v[d]));
  return worst;
}

Eigen::VectorXd flatten(std::span<const Vec3> v) {
  Eigen::VectorXd flat(static_cast<Eigen::Index>(3 * v.size()));
  for (std::size_t n = 0; n < v.size(); ++n) flat.segment<3>(3 * n) = v[n];
  return flat;
}

void unflatten(const Eigen::VectorXd& flat, std::span<Vec3> v) {
  for (std::size_t n = 0; n < v.size(); ++n) v[n] = flat.segment<3>(3 * n);
}

}  // namespace warpslice::models_detail
