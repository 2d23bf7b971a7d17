#pragma once
// The rotation of a deformation gradient's polar decomposition F = R S, as the corotational
// model needs it once per element and iteration.
#include <cmath>

#include <Eigen/Dense>
#include <Eigen/SVD>

namespace warpslice {

/// R of F = R S with S symmetric positive semi-definite. For det F <= 0 (inverted or flat
/// elements) the axis of the smallest singular value is flipped, so R is always a proper rotation:
/// the rotation closest to F, which pushes an inverted element back instead of mirroring it.
///
/// Well-conditioned F (all but degenerate elements) go through Higham's scaled Newton iteration
/// X <- (g X + X^-T / g) / 2, about 3x faster than a 3 x 3 SVD and equal to it within rounding;
/// the rest through the SVD.
inline Eigen::Matrix3d polar_rotation(const Eigen::Matrix3d& f) {
  const double scale = f.cwiseAbs().maxCoeff();
  if (scale > 0.0 && std::isfinite(scale)) {
    Eigen::Matrix3d x = f / scale;
    double det = x.determinant();
    // Below this the Newton iterate's inverse loses digits; the SVD keeps them.
    if (det > 1e-6) {
      bool scaling = true;
      for (int iteration = 0; iteration < 20; ++iteration) {
        const double gamma = scaling ? std::cbrt(1.0 / det) : 1.0;
        const Eigen::Matrix3d next = 0.5 * (gamma * x + x.inverse().transpose() / gamma);
        const double change = (next - x).cwiseAbs().maxCoeff();
        x = next;
        if (change < 1e-15) return x;
        // Scaling speeds up the first steps but spoils the last digits of quadratic convergence.
        if (change < 1e-3) scaling = false;
        det = x.determinant();
      }
    }
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(f, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  if ((u * v.transpose()).determinant() < 0.0) u.col(2) = -u.col(2);
  return u * v.transpose();
}

}  // namespace warpslice
