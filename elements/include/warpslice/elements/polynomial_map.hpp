#pragma once
// An element's map written as a polynomial in its reference coordinates, x(xi) = sum_m a_m m(xi),
// with the coefficients a_m formed once from the nodes. The slicer evaluates a curved element's
// map and Jacobian a few times per pixel: in this form a point costs 8 to 10 vector
// multiply-adds and the Jacobian as many, where the shape-function sums cost 24 to 30 and 72 to 90.
//   Tet4:  1, r, s, t   (affine; a mixed mesh maps its tets per pixel beside the curved cells)
//   Hex8:  1, r, s, t, rs, rt, st, rst   (the trilinear map on the unit cube)
//   Tet10: 1, r, s, t, rr, ss, tt, rs, rt, st   (the quadratic map on the unit tetrahedron)
//   Wedge6: 1, r, s, t, rt, st   (linear on the triangle times linear in t)
//   Pyr5:  the hexahedron's, its top four nodes all the apex
#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/pyr5.hpp"
#include "warpslice/elements/tet10.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/elements/wedge6.hpp"

namespace warpslice {

template <class Element>
struct MonomialBasis;

template <>
struct MonomialBasis<Tet4> {
  static constexpr int kCount = 4;
  static std::array<double, kCount> values(const Eigen::Vector3d& xi) { return {1.0, xi[0], xi[1], xi[2]}; }
  static Eigen::Vector3d node(int k) {
    const auto& c = Tet4::kCorners[static_cast<std::size_t>(k)];
    return {double(c[0]), double(c[1]), double(c[2])};
  }
  static Eigen::Vector3d point(const std::array<Eigen::Vector3d, kCount>& a, const Eigen::Vector3d& xi) {
    return a[0] + xi[0] * a[1] + xi[1] * a[2] + xi[2] * a[3];
  }
  static Eigen::Matrix3d jacobian(const std::array<Eigen::Vector3d, kCount>& a, const Eigen::Vector3d&) {
    Eigen::Matrix3d j;
    j << a[1], a[2], a[3];
    return j;
  }
  static Eigen::Vector3d derivative_bounds(const std::array<Eigen::Vector3d, kCount>& a) {
    return {a[1].norm(), a[2].norm(), a[3].norm()};
  }
  static double jacobian_lipschitz(const std::array<Eigen::Vector3d, kCount>&) { return 0.0; }  // J is constant
};

template <>
struct MonomialBasis<Hex8> {
  static constexpr int kCount = 8;
  static std::array<double, kCount> values(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    return {1.0, r, s, t, r * s, r * t, s * t, r * s * t};
  }
  static Eigen::Vector3d node(int k) {
    const auto& c = Hex8::kCorners[static_cast<std::size_t>(k)];
    return {double(c[0]), double(c[1]), double(c[2])};
  }
  static Eigen::Vector3d point(const std::array<Eigen::Vector3d, kCount>& a, const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    return a[0] + r * (a[1] + s * a[4] + t * a[5] + (s * t) * a[7]) + s * (a[2] + t * a[6]) + t * a[3];
  }
  static Eigen::Matrix3d jacobian(const std::array<Eigen::Vector3d, kCount>& a, const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    Eigen::Matrix3d j;
    j.col(0) = a[1] + s * a[4] + t * a[5] + (s * t) * a[7];
    j.col(1) = a[2] + r * a[4] + t * a[6] + (r * t) * a[7];
    j.col(2) = a[3] + r * a[5] + s * a[6] + (r * s) * a[7];
    return j;
  }
  // Over the unit cube, |dx/dr| <= |a1| + |a4| + |a5| + |a7| (s, t in [0, 1]); likewise s and t.
  static Eigen::Vector3d derivative_bounds(const std::array<Eigen::Vector3d, kCount>& a) {
    const auto n = [&](int m) { return a[static_cast<std::size_t>(m)].norm(); };
    return {n(1) + n(4) + n(5) + n(7), n(2) + n(4) + n(6) + n(7), n(3) + n(5) + n(6) + n(7)};
  }
  // ||J(xi) - J(eta)||_inf <= L ||xi - eta||_inf for xi, eta in [-0.5, 1.5]^3 (Newton's iterates
  // may leave the cube): dJ/dr has columns a4 + t a7 and a5 + s a7, so its row sums are at most
  // |a4| + |a5| + 3 |a7| (max norms); likewise for s and t.
  static double jacobian_lipschitz(const std::array<Eigen::Vector3d, kCount>& a) {
    const auto n = [&](int m) { return a[static_cast<std::size_t>(m)].cwiseAbs().maxCoeff(); };
    return 2.0 * (n(4) + n(5) + n(6)) + 9.0 * n(7);
  }
};

template <>
struct MonomialBasis<Tet10> {
  static constexpr int kCount = 10;
  static std::array<double, kCount> values(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    return {1.0, r, s, t, r * r, s * s, t * t, r * s, r * t, s * t};
  }
  static Eigen::Vector3d node(int k) {
    // Corners at the origin and the unit points (xi: the barycentric coordinates of corners 1..3);
    // node 4 + e at the middle of edge e.
    const auto corner = [](int c) -> Eigen::Vector3d {
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      if (c > 0) x[c - 1] = 1.0;
      return x;
    };
    if (k < 4) return corner(k);
    const auto& e = Tet10::kEdges[static_cast<std::size_t>(k - 4)];
    return 0.5 * (corner(e[0]) + corner(e[1]));
  }
  static Eigen::Vector3d point(const std::array<Eigen::Vector3d, kCount>& a, const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    return a[0] + r * (a[1] + r * a[4] + s * a[7] + t * a[8]) + s * (a[2] + s * a[5] + t * a[9]) +
           t * (a[3] + t * a[6]);
  }
  static Eigen::Matrix3d jacobian(const std::array<Eigen::Vector3d, kCount>& a, const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    Eigen::Matrix3d j;
    j.col(0) = a[1] + (2.0 * r) * a[4] + s * a[7] + t * a[8];
    j.col(1) = a[2] + (2.0 * s) * a[5] + r * a[7] + t * a[9];
    j.col(2) = a[3] + (2.0 * t) * a[6] + r * a[8] + s * a[9];
    return j;
  }
  // Over the unit tetrahedron every coordinate lies in [0, 1].
  static Eigen::Vector3d derivative_bounds(const std::array<Eigen::Vector3d, kCount>& a) {
    const auto n = [&](int m) { return a[static_cast<std::size_t>(m)].norm(); };
    return {n(1) + 2.0 * n(4) + n(7) + n(8), n(2) + 2.0 * n(5) + n(7) + n(9), n(3) + 2.0 * n(6) + n(8) + n(9)};
  }
  // The second derivatives are constant: dJ/dr has columns 2 a4, a7, a8 (so row sums at most
  // 2 |a4| + |a7| + |a8|, max norms), dJ/ds a7, 2 a5, a9 and dJ/dt a8, a9, 2 a6. Valid everywhere.
  static double jacobian_lipschitz(const std::array<Eigen::Vector3d, kCount>& a) {
    const auto n = [&](int m) { return a[static_cast<std::size_t>(m)].cwiseAbs().maxCoeff(); };
    return 2.0 * (n(4) + n(5) + n(6)) + 2.0 * (n(7) + n(8) + n(9));
  }
};

template <>
struct MonomialBasis<Wedge6> {
  static constexpr int kCount = 6;
  static std::array<double, kCount> values(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    return {1.0, r, s, t, r * t, s * t};
  }
  static Eigen::Vector3d node(int k) {
    const auto& c = Wedge6::kCorners[static_cast<std::size_t>(k)];
    return {double(c[0]), double(c[1]), double(c[2])};
  }
  static Eigen::Vector3d point(const std::array<Eigen::Vector3d, kCount>& a, const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    return a[0] + r * (a[1] + t * a[4]) + s * (a[2] + t * a[5]) + t * a[3];
  }
  static Eigen::Matrix3d jacobian(const std::array<Eigen::Vector3d, kCount>& a, const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2];
    Eigen::Matrix3d j;
    j.col(0) = a[1] + t * a[4];
    j.col(1) = a[2] + t * a[5];
    j.col(2) = a[3] + r * a[4] + s * a[5];
    return j;
  }
  // Over the prism (r, s, t, r + s in [0, 1]).
  static Eigen::Vector3d derivative_bounds(const std::array<Eigen::Vector3d, kCount>& a) {
    const auto n = [&](int m) { return a[static_cast<std::size_t>(m)].norm(); };
    return {n(1) + n(4), n(2) + n(5), n(3) + std::max(n(4), n(5))};
  }
  // J is linear: dJ/dt has columns a4, a5, 0, dJ/dr 0, 0, a4 and dJ/ds 0, 0, a5, so a row of
  // J(xi) - J(eta) is at most 2 (|a4| + |a5|) ||xi - eta|| (max norms). Valid everywhere.
  static double jacobian_lipschitz(const std::array<Eigen::Vector3d, kCount>& a) {
    const auto n = [&](int m) { return a[static_cast<std::size_t>(m)].cwiseAbs().maxCoeff(); };
    return 2.0 * (n(4) + n(5));
  }
};

/// The pyramid is the hexahedron whose top face is its apex: the same monomials, whose
/// coefficients come from the nodes through kNodeOfPoint (hexahedron corner -> pyramid node).
template <>
struct MonomialBasis<Pyr5> : MonomialBasis<Hex8> {
  static constexpr std::array<int, 8> kNodeOfPoint = Pyr5::kHexNodes;
};

/// The map of one element in monomial form. Equal to map_point / map_jacobian up to rounding.
template <class Element>
class PolynomialMap {
 public:
  using Basis = MonomialBasis<Element>;
  static constexpr int kCount = Basis::kCount;
  // One monomial per interpolation point; the points are the nodes, or (Pyr5) the corners of
  // the element the type collapses, each standing for one node (Basis::kNodeOfPoint).
  static constexpr bool kCollapsed = requires { Basis::kNodeOfPoint; };
  static_assert(kCollapsed || kCount == Element::kNumNodes,
                "one monomial per node: the nodal values fix the polynomial");

  PolynomialMap() = default;
  explicit PolynomialMap(const ElementNodes<Element>& x) {
    // The slicer builds one per element it enters (twice, deformed and rest): only the nonzero
    // entries of the node-to-coefficient matrix, without a branch.
    const Terms& terms = coefficient_terms();
    for (auto& a : m_a) a.setZero();
    for (int k = 0; k < terms.count; ++k) {
      const Term& t = terms.term[static_cast<std::size_t>(k)];
      m_a[t.monomial] += t.weight * x[t.node];
    }
    m_jacobian_lipschitz = Basis::jacobian_lipschitz(m_a);
  }
  Eigen::Vector3d point(const Eigen::Vector3d& xi) const { return Basis::point(m_a, xi); }
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& xi) const { return Basis::jacobian(m_a, xi); }
  /// Upper bounds of |dx/dxi_d| over the reference element (mm per reference unit).
  Eigen::Vector3d derivative_bounds() const { return Basis::derivative_bounds(m_a); }
  /// L with ||J(xi) - J(eta)||_inf <= L ||xi - eta||_inf near the reference element (what
  /// Newton's convergence theorems call the Lipschitz constant of the Jacobian).
  double jacobian_lipschitz() const { return m_jacobian_lipschitz; }

 private:
  // a = C x with C the inverse of the monomials at the reference nodes (the polynomial that
  // takes the value x_k at node k). Its entries are small integers; rounding them to those makes
  // an affine element's polynomial exact.
  struct Term {
    std::size_t monomial, node;
    double weight;
  };
  struct Terms {
    std::array<Term, kCount * kCount> term;
    int count = 0;
  };
  static const Terms& coefficient_terms() {
    static const Terms terms = [] {
      Terms t;
      const auto& c = coefficients_from_nodes();
      for (int m = 0; m < kCount; ++m) {
        // Points that stand for the same node add up to one term.
        std::array<double, Element::kNumNodes> weight{};
        for (int k = 0; k < kCount; ++k) weight[static_cast<std::size_t>(node_of_point(k))] += c(m, k);
        for (int n = 0; n < Element::kNumNodes; ++n)
          if (weight[static_cast<std::size_t>(n)] != 0.0)
            t.term[static_cast<std::size_t>(t.count++)] = {std::size_t(m), std::size_t(n), weight[std::size_t(n)]};
      }
      return t;
    }();
    return terms;
  }
  static constexpr int node_of_point(int k) {
    if constexpr (kCollapsed)
      return Basis::kNodeOfPoint[static_cast<std::size_t>(k)];
    else
      return k;
  }
  static Eigen::Matrix<double, kCount, kCount> coefficients_from_nodes() {
    Eigen::Matrix<double, kCount, kCount> v;
    for (int k = 0; k < kCount; ++k) {
      const auto m = Basis::values(Basis::node(k));
      for (int j = 0; j < kCount; ++j) v(k, j) = m[static_cast<std::size_t>(j)];
    }
    Eigen::Matrix<double, kCount, kCount> inverse = v.fullPivLu().inverse();
    for (int i = 0; i < kCount; ++i)
      for (int j = 0; j < kCount; ++j)
        if (std::abs(inverse(i, j) - std::round(inverse(i, j))) < 1e-9) inverse(i, j) = std::round(inverse(i, j));
    return inverse;
  }
  std::array<Eigen::Vector3d, kCount> m_a{};
  double m_jacobian_lipschitz = 0.0;
};

}  // namespace warpslice
