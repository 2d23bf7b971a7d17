#pragma once
// What every element type gives through its shape functions: the map from reference to world
// coordinates, its Jacobian, and its inverse (the "undeforming" of a deformed-space point).
// Element types: those of element_registry.hpp. Everything is resolved at compile time; no virtual calls.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

namespace warpslice {

template <class Element>
using ElementNodes = std::array<Eigen::Vector3d, Element::kNumNodes>;

/// x(xi) = sum_k N_k(xi) x_k.
template <class Element>
Eigen::Vector3d map_point(const ElementNodes<Element>& x, const Eigen::Vector3d& xi) {
  const auto n = Element::shape_functions(xi);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int k = 0; k < Element::kNumNodes; ++k) p += n[k] * x[k];
  return p;
}

/// dx/dxi (column d: derivative along xi_d).
template <class Element>
Eigen::Matrix3d map_jacobian(const ElementNodes<Element>& x, const Eigen::Vector3d& xi) {
  const auto g = Element::shape_gradients(xi);
  Eigen::Matrix3d j = Eigen::Matrix3d::Zero();
  for (int k = 0; k < Element::kNumNodes; ++k)
    for (int d = 0; d < 3; ++d) j.col(d) += g(k, d) * x[k];
  return j;
}

struct InverseMapOptions {
  double tolerance = 1e-12;  ///< on the Newton step in reference coordinates
  int max_iterations = 30;
  /// How far outside the reference element the bracketing fallback looks (reference units), so
  /// that a point just outside still gets coordinates that say which neighbour holds it.
  double bracket_margin = 0.5;
};

struct InverseMapResult {
  Eigen::Vector3d xi = Eigen::Vector3d::Constant(std::nan(""));
  int iterations = 0;      ///< Newton iterations, all tries together
  bool converged = false;  ///< x(xi) = p to the tolerance
  bool bracketed = false;  ///< Newton alone failed; the bracketing search found it
  /// The bracketing search ruled out every part of the (widened) reference cube: p is not in its
  /// image. False when it found p, gave up, or did not run.
  bool excluded = false;
};

/// The element's map through its shape functions; inverse_map also takes any other object with
/// the same point and jacobian (PolynomialMap).
template <class Element>
struct NodalMap {
  const ElementNodes<Element>& x;
  Eigen::Vector3d point(const Eigen::Vector3d& xi) const { return map_point<Element>(x, xi); }
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& xi) const { return map_jacobian<Element>(x, xi); }
};

namespace element_detail {

// The element's extent (largest coordinate difference from node 0), the scale of its tolerances.
template <class Element>
double element_size(const ElementNodes<Element>& x) {
  double size = 0.0;
  for (int k = 1; k < Element::kNumNodes; ++k) size = std::max(size, (x[k] - x[0]).cwiseAbs().maxCoeff());
  return size;
}

// Newton's step from xi, halved until the residual falls (at most 10 times): the fraction of
// the step taken, with xi, its residual r and r2 = |r|^2 moved along; 0 when none lowers it.
template <class Map>
double damped_step(const Map& x, const Eigen::Vector3d& p, const Eigen::Vector3d& step, Eigen::Vector3d& xi,
                   Eigen::Vector3d& r, double& r2) {
  double alpha = 1.0;
  for (int halving = 0; halving <= 10; ++halving, alpha *= 0.5) {
    const Eigen::Vector3d trial = xi + alpha * step;
    const Eigen::Vector3d trial_r = x.point(trial) - p;
    const double trial_r2 = trial_r.squaredNorm();
    if (trial_r2 < r2) {
      xi = trial, r = trial_r, r2 = trial_r2;
      return alpha;
    }
  }
  return 0.0;
}

// Damped Newton on x(xi) = p (damped_step).
template <class Map>
bool newton(const Map& x, const Eigen::Vector3d& p, const InverseMapOptions& options, InverseMapResult& result,
            Eigen::Vector3d xi, double size) {
  Eigen::Vector3d r = x.point(xi) - p;
  double r2 = r.squaredNorm();
  const double converged2 = 1e-28 * size * size, floor2 = 1e-20 * size * size;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (r2 <= converged2) {
      result.xi = xi;
      return true;
    }
    const Eigen::Matrix3d j = x.jacobian(xi);
    const double det = j.determinant();
    if (!(std::abs(det) > 1e-14 * size * size * size)) return false;
    const Eigen::Vector3d step = -j.inverse() * r;
    ++result.iterations;
    const double alpha = damped_step(x, p, step, xi, r, r2);
    if (alpha == 0.0) {
      // No step lowers the residual: converged if it is already at rounding level.
      if (r2 <= floor2) {
        result.xi = xi;
        return true;
      }
      return false;
    }
    if ((alpha * step).cwiseAbs().maxCoeff() <= options.tolerance) {
      result.xi = xi;
      return true;
    }
  }
  return false;
}

// Subdivision of the reference box: a sub-box can hold the solution only if p lies in the
// bounding box of its mapped corners (the image of a box under a multilinear map lies in the
// convex hull of its corners' images), so the solution is never discarded. Ends with Newton
// from the small boxes left, preferring a solution inside the element (the box may reach beyond
// it: a wedge's prism is half the cube).
template <class Element, class Map>
bool bracket(const Map& x, const Eigen::Vector3d& p, const InverseMapOptions& options, InverseMapResult& result,
             double size) {
  struct Box {
    Eigen::Vector3d lo;
    double size;
  };
  constexpr std::size_t kMaxBoxes = 512;
  std::vector<Box> boxes{{Eigen::Vector3d::Constant(-options.bracket_margin), 1.0 + 2.0 * options.bracket_margin}};
  std::vector<Box> next;
  auto may_hold = [&](const Box& b) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner = b.lo + b.size * Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      const Eigen::Vector3d q = x.point(corner);
      lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    }
    const double slack = 1e-12 * (hi - lo).cwiseAbs().maxCoeff() + 1e-300;
    return (p.array() >= lo.array() - slack).all() && (p.array() <= hi.array() + slack).all();
  };
  while (!boxes.empty()) {
    if (boxes.front().size < 1e-4) {
      bool found = false;
      Eigen::Vector3d first = Eigen::Vector3d::Zero();
      for (const Box& b : boxes) {
        if (!newton(x, p, options, result, b.lo + Eigen::Vector3d::Constant(0.5 * b.size), size)) continue;
        if (Element::contains(result.xi, 1e-9)) return true;
        if (!found) found = true, first = result.xi;
      }
      if (found) result.xi = first;
      return found;
    }
    next.clear();
    for (const Box& b : boxes)
      for (int c = 0; c < 8; ++c) {
        const Box child{b.lo + 0.5 * b.size * Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1), 0.5 * b.size};
        if (may_hold(child)) next.push_back(child);
      }
    if (next.size() > kMaxBoxes) return false;  // a map too degenerate to bracket
    boxes.swap(next);
  }
  result.excluded = true;  // p is not in the image of the (widened) reference box
  return false;
}

}  // namespace element_detail

/// Reference coordinates of world point p in the element with nodes x, by damped Newton from
/// `start` (warm start: the neighbouring pixel's answer). When Newton fails (singular Jacobian,
/// no descent, iteration cap), elements with a multilinear map (hexahedra, wedges, pyramids) fall
/// back to a bracketing search over the unit cube;
/// Tet10 retries Newton from its corner tet's barycentric estimate. A point outside the element
/// may still converge, to reference coordinates outside it: the caller checks
/// Element::contains(result.xi). `x` is the element's map (NodalMap, PolynomialMap: anything with
/// point and jacobian); `size` the element's extent, the scale of the tolerances.
template <class Element, class Map>
InverseMapResult inverse_map(const Map& x, double size, const Eigen::Vector3d& p, const Eigen::Vector3d& start,
                             const InverseMapOptions& options = {}) {
  InverseMapResult result;
  if (element_detail::newton(x, p, options, result, start, size)) {
    result.converged = true;
    // A curved element's map can fold outside it: a preimage outside does not rule out one
    // inside, which the fallback below looks for.
    if (Element::kAffine) return result;
    if (Element::contains(result.xi, 1e-9)) return result;
  }
  InverseMapResult fallback;
  fallback.iterations = result.iterations;
  if constexpr (Element::kMultilinear && !Element::kAffine) {
    fallback.converged = fallback.bracketed = element_detail::bracket<Element>(x, p, options, fallback, size);
  } else {
    // The corner tet's barycentric coordinates: exact for straight edges, close for mildly curved.
    const Eigen::Vector3d x0 = x.point(Eigen::Vector3d::Zero());
    Eigen::Matrix3d d;
    d << x.point(Eigen::Vector3d::UnitX()) - x0, x.point(Eigen::Vector3d::UnitY()) - x0,
        x.point(Eigen::Vector3d::UnitZ()) - x0;
    const Eigen::Vector3d estimate = d.inverse() * (p - x0);
    fallback.converged = estimate.allFinite() && element_detail::newton(x, p, options, fallback, estimate, size);
  }
  if (fallback.converged && (!result.converged || Element::contains(fallback.xi, 1e-9))) return fallback;
  result.iterations = fallback.iterations;
  result.excluded = fallback.excluded;
  return result;
}

/// The same, through the shape functions of the nodes x.
template <class Element>
InverseMapResult inverse_map(const ElementNodes<Element>& x, const Eigen::Vector3d& p, const Eigen::Vector3d& start,
                             const InverseMapOptions& options = {}) {
  return inverse_map<Element>(NodalMap<Element>{x}, element_detail::element_size<Element>(x), p, start, options);
}

}  // namespace warpslice
