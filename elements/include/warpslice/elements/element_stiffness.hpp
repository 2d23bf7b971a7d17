#pragma once
// Small-strain isotropic stiffness of any element type by its quadrature rule.
#include <Eigen/Dense>

#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/quadrature.hpp"

namespace warpslice {

enum class VolumetricIntegration {
  Full,  ///< every term with the element's rule
  /// B-bar by mean dilatation (Nagtegaal et al. 1974; Hughes 1980): the lambda (volumetric) term
  /// acts on the element's mean volumetric strain, (1/V) integral of div u, so the element does
  /// not lock as nu -> 0.5; exact for constant strain, so it passes the patch test on any shape.
  MeanDilatation,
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
  const bool mean_dilatation = integration == VolumetricIntegration::MeanDilatation;
  Eigen::Matrix<double, kN, 3> mean_gradient = Eigen::Matrix<double, kN, 3>::Zero();  // integral of g dV
  double volume = 0.0;
  bool ok = true;
  for (const QuadraturePoint& q : Element::quadrature()) {
    const Eigen::Matrix3d j = map_jacobian<Element>(x, q.xi);
    const double det = j.determinant();
    ok = ok && det > 0.0;
    const Eigen::Matrix<double, kN, 3> g = Element::shape_gradients(q.xi) * j.inverse();
    const double dv = q.weight * det;
    volume += dv, mean_gradient += dv * g;
    const double lambda_here = mean_dilatation ? 0.0 : lambda;
    for (int a = 0; a < kN; ++a)
      for (int b = 0; b < kN; ++b) {
        const Eigen::Vector3d ga = g.row(a).transpose(), gb = g.row(b).transpose();
        k.template block<3, 3>(3 * a, 3 * b) +=
            dv *
            (lambda_here * ga * gb.transpose() + mu * (gb * ga.transpose() + ga.dot(gb) * Eigen::Matrix3d::Identity()));
      }
  }
  if (mean_dilatation && volume > 0.0)
    for (int a = 0; a < kN; ++a)
      for (int b = 0; b < kN; ++b)
        k.template block<3, 3>(3 * a, 3 * b) +=
            lambda / volume * mean_gradient.row(a).transpose() * mean_gradient.row(b);
  if (valid) *valid = ok;
  return k;
}

}  // namespace warpslice
