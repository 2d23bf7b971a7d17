#pragma once
// Small-strain isotropic stiffness of any element type by its quadrature rule.
#include <Eigen/Dense>

#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/quadrature.hpp"

namespace warpslice {

enum class VolumetricIntegration {
  Full,              ///< every term with the element's rule
  SelectiveReduced,  ///< the lambda (volumetric) term at the centroid only (Hughes 1980): no volumetric locking as nu -> 0.5
};

template <class Element>
using ElementStiffness = Eigen::Matrix<double, 3 * Element::kNumNodes, 3 * Element::kNumNodes>;

/// K = integral over the element of B^T D B, node-major (u0x u0y u0z u1x ...), Lame parameters
/// lambda and mu: per point, K_ab += dV (lambda g_a g_b^T + mu g_b g_a^T + mu (g_a . g_b) I) with
/// g the world gradients of the shape functions. Returns false in `valid` (if given) when the
/// Jacobian is not positive at some point used (an inverted or degenerate element).
template <class Element>
ElementStiffness<Element> linear_elastic_stiffness(const ElementNodes<Element>& x, double lambda, double mu,
                                                   VolumetricIntegration integration = VolumetricIntegration::Full,
                                                   bool* valid = nullptr) {
  constexpr int kN = Element::kNumNodes;
  ElementStiffness<Element> k = ElementStiffness<Element>::Zero();
  bool ok = true;
  auto add = [&](const Eigen::Vector3d& xi, double weight, double lambda_part, double mu_part) {
    const Eigen::Matrix3d j = map_jacobian<Element>(x, xi);
    const double det = j.determinant();
    ok = ok && det > 0.0;
    const Eigen::Matrix<double, kN, 3> g = Element::shape_gradients(xi) * j.inverse();
    const double dv = weight * det;
    for (int a = 0; a < kN; ++a)
      for (int b = 0; b < kN; ++b) {
        const Eigen::Vector3d ga = g.row(a).transpose(), gb = g.row(b).transpose();
        k.template block<3, 3>(3 * a, 3 * b) +=
            dv * (lambda_part * ga * gb.transpose() + mu_part * (gb * ga.transpose() + ga.dot(gb) * Eigen::Matrix3d::Identity()));
      }
  };
  const bool reduced = integration == VolumetricIntegration::SelectiveReduced;
  for (const QuadraturePoint& q : Element::quadrature()) add(q.xi, q.weight, reduced ? 0.0 : lambda, mu);
  if (reduced) add(Element::centroid(), Element::kReferenceVolume, lambda, 0.0);
  if (valid) *valid = ok;
  return k;
}

}  // namespace warpslice
