#pragma once
// Undeforming a point to a stated accuracy in the rest frame, rather than to rounding level.
//
// The error of reference coordinates xi against the true preimage xi* is, to first order,
// e = J^-1 r with r = x(xi) - p the forward-map residual; in the rest frame that error moves
// the point by at most sum_d |e_d| max|dX/dxi_d|. So
//     rest error <= 2 * ||J^-1||_inf * |r|_inf * sum_d max|dX/dxi_d|
// (the 2 covers the change of J^-1 over the step and the second-order term) is a certificate
// that needs only the residual, which Newton's line search computes anyway. Newton stops as
// soon as its iterate is certified: a good predictor needs no Jacobian at a loose tolerance,
// and one or two at 1e-9 mm.
#include <Eigen/Dense>

#include "warpslice/elements/polynomial_map.hpp"

namespace warpslice {

struct CertifiedInverseResult {
  Eigen::Vector3d xi = Eigen::Vector3d::Constant(std::nan(""));
  int iterations = 0;      ///< Newton steps (Jacobians formed)
  bool certified = false;  ///< rest error of xi certified below the tolerance
};

/// Newton on the deformed map from `start`, stopped when the rest error is certified below
/// tolerance_mm. rest_scale: sum_d max|dX/dxi_d| of the rest map (PolynomialMap::derivative_bounds).
/// inverse_norm: ||J^-1||_inf at a nearby point of the same element, or 0 for none; updated on
/// return, so that the next pixel can certify its predictor without forming a Jacobian.
/// Not certified: singular Jacobian, no descent or the iteration cap; the caller falls back to
/// inverse_map.
template <class Element>
CertifiedInverseResult certified_inverse_map(const PolynomialMap<Element>& deformed, double rest_scale,
                                             const Eigen::Vector3d& p, const Eigen::Vector3d& start,
                                             double tolerance_mm, double& inverse_norm, int max_iterations = 12) {
  CertifiedInverseResult result;
  // The certificate assumes the linearization holds: the estimated error in reference units
  // must be small against the element too.
  constexpr double kSafety = 2.0, kLinearRange = 1e-3;
  const auto certifies = [&](double norm, const Eigen::Vector3d& r) {
    const double e = norm * r.cwiseAbs().maxCoeff();
    return e <= kLinearRange && kSafety * e * rest_scale <= tolerance_mm;
  };
  Eigen::Vector3d xi = start;
  Eigen::Vector3d r = deformed.point(xi) - p;
  if (inverse_norm > 0.0 && certifies(inverse_norm, r)) {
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
    inverse_norm = norm;
    if (certifies(norm, r)) {
      result.xi = xi, result.certified = true;
      return result;
    }
    const Eigen::Vector3d step = -j_inverse * r;
    ++result.iterations;
    double alpha = 1.0;
    bool accepted = false;
    for (int halving = 0; halving <= 10; ++halving, alpha *= 0.5) {
      const Eigen::Vector3d trial = xi + alpha * step;
      const Eigen::Vector3d trial_r = deformed.point(trial) - p;
      const double trial_r2 = trial_r.squaredNorm();
      if (trial_r2 < r2) {
        xi = trial, r = trial_r, r2 = trial_r2, accepted = true;
        break;
      }
    }
    if (!accepted) break;
    // A short step barely changes J: its inverse still certifies the new iterate.
    if ((alpha * step).cwiseAbs().maxCoeff() <= kLinearRange && certifies(norm, r)) {
      result.xi = xi, result.certified = true;
      return result;
    }
  }
  inverse_norm = 0.0;
  return result;
}

}  // namespace warpslice
