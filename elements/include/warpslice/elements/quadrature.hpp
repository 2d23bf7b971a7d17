#pragma once
// A quadrature point in an element's reference coordinates.
#include <Eigen/Dense>

namespace warpslice {

/// Integrates f over the reference element as the sum of weight * f(xi).
struct QuadraturePoint {
  Eigen::Vector3d xi;
  double weight;
};

}  // namespace warpslice
