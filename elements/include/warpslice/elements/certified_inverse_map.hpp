#pragma once
// Undeforming a point to a stated accuracy in the rest frame, rather than to rounding level.
//
// Kantorovich's theorem: at reference coordinates xi with beta >= ||J(xi)^-1||, residual
// r = x(xi) - p, eta = beta |r| and L the Lipschitz constant of J, if beta L eta <= 1/2 then the
// preimage lies within 2 eta of xi (max norms throughout). Moving by at most 2 eta in reference
// coordinates moves the rest point by at most 2 eta sum_d max|dX/dxi_d|, so
//     beta L eta <= 1/2   and   2 eta sum_d max|dX/dxi_d| <= tolerance
// certify xi. The check needs only the residual, which Newton's line search computes anyway,
// and a bound of ||J^-1|| at xi: the one formed at a nearby point, widened by Banach's lemma,
// ||J(xi)^-1|| <= beta_0 / (1 - beta_0 L |xi - xi_0|). So a good predictor needs no Jacobian at
// a loose tolerance, and one or two at 1e-9 mm.
#include <limits>

#include <Eigen/Dense>

#include "warpslice/elements/polynomial_map.hpp"

namespace warpslice {

/// ||J^-1||_inf formed at a point of an element, for the certificates of points near it.
struct InverseNormHint {
  double norm = 0.0;  ///< 0: none
  Eigen::Vector3d at = Eigen::Vector3d::Zero();
};

struct CertifiedInverseResult {
  Eigen::Vector3d xi = Eigen::Vector3d::Constant(std::nan(""));
  int iterations = 0;      ///< Newton steps (Jacobians formed)
  bool certified = false;  ///< rest error of xi certified below the tolerance
};

/// Newton on the deformed map from `start`, stopped when the rest error is certified below
/// tolerance_mm. rest_scale: sum_d max|dX/dxi_d| of the rest map (PolynomialMap::derivative_bounds).
/// hint: the last ||J^-1|| formed in this element, or none; updated on return, so that the next
/// pixel can certify its predictor without forming a Jacobian.
/// Not certified: singular Jacobian, no descent or the iteration cap; the caller falls back to
/// inverse_map.
template <class Element>
CertifiedInverseResult certified_inverse_map(const PolynomialMap<Element>& deformed, double rest_scale,
                                             const Eigen::Vector3d& p, const Eigen::Vector3d& start,
                                             double tolerance_mm, InverseNormHint& hint, int max_iterations = 12) {
  CertifiedInverseResult result;
  const double lipschitz = deformed.jacobian_lipschitz();
  const auto inverse_norm_at = [&](const Eigen::Vector3d& xi) {
    const double drift = hint.norm * lipschitz * (xi - hint.at).cwiseAbs().maxCoeff();
    return drift <= 0.5 ? hint.norm / (1.0 - drift) : std::numeric_limits<double>::infinity();
  };
  const auto certifies = [&](double beta, const Eigen::Vector3d& r) {
    const double eta = beta * r.cwiseAbs().maxCoeff();
    return beta * lipschitz * eta <= 0.5 && 2.0 * eta * rest_scale <= tolerance_mm;
  };
  Eigen::Vector3d xi = start;
  Eigen::Vector3d r = deformed.point(xi) - p;
  if (hint.norm > 0.0 && certifies(inverse_norm_at(xi), r)) {
    result.xi = xi, result.certified = true;
    return result;
  }
  double r2 = r.squaredNorm();
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const Eigen::Matrix3d j = deformed.jacobian(xi);
    const double det = j.determinant();
    if (!std::isfinite(det) || det == 0.0) break;
    const Eigen::Matrix3d j_inverse = j.inverse();
    const double norm = j_inverse.cwiseAbs().rowwise().sum().maxCoeff();
    if (!std::isfinite(norm)) break;
    hint = {norm, xi};
    if (certifies(norm, r)) {
      result.xi = xi, result.certified = true;
      return result;
    }
    ++result.iterations;
    if (element_detail::damped_step(deformed, p, Eigen::Vector3d(-j_inverse * r), xi, r, r2) == 0.0) break;
    // The Jacobian just formed, widened to the new iterate, may already certify it.
    if (certifies(inverse_norm_at(xi), r)) {
      result.xi = xi, result.certified = true;
      return result;
    }
  }
  hint.norm = 0.0;
  return result;
}

}  // namespace warpslice
