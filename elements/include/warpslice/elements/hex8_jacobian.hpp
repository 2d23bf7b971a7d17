#pragma once
// Whether a trilinear hexahedron folds: the sign of its Jacobian determinant over the whole cell,
// not at its corners only (a cell can be positive at all eight corners and fold inside).
//
// det J is a polynomial of degree 2 in each of r, s and t, so it has 27 coefficients in the
// tensor Bernstein basis; they bound it (det J lies between their minimum and maximum on the
// cell) and equal it at the corners. All positive: the cell is valid. A corner one not positive:
// it folds. Otherwise the cell is halved (de Casteljau) until one of the two holds on every part
// (Johnen, Remacle and Geuzaine, J. Comput. Phys. 233, 2013).
#include <algorithm>
#include <array>

#include <Eigen/Dense>

#include "warpslice/elements/hex8.hpp"

namespace warpslice {

namespace hex8_detail {

// Bernstein coefficients of det J, index [r][s][t].
using JacobianCoefficients = std::array<std::array<std::array<double, 3>, 3>, 3>;

// Halves the coefficients along one axis at its middle: left and right part.
inline void split(const JacobianCoefficients& b, int axis, JacobianCoefficients& left, JacobianCoefficients& right) {
  for (int u = 0; u < 3; ++u)
    for (int v = 0; v < 3; ++v) {
      const auto at = [&](const JacobianCoefficients& c, int k) -> const double& {
        return axis == 0 ? c[k][u][v] : axis == 1 ? c[u][k][v] : c[u][v][k];
      };
      const auto set = [&](JacobianCoefficients& c, int k, double x) {
        (axis == 0 ? c[k][u][v] : axis == 1 ? c[u][k][v] : c[u][v][k]) = x;
      };
      const double b0 = at(b, 0), b1 = at(b, 1), b2 = at(b, 2);
      const double middle = 0.25 * (b0 + 2.0 * b1 + b2);
      set(left, 0, b0), set(left, 1, 0.5 * (b0 + b1)), set(left, 2, middle);
      set(right, 0, middle), set(right, 1, 0.5 * (b1 + b2)), set(right, 2, b2);
    }
}

}  // namespace hex8_detail

/// Bernstein coefficients of the Jacobian determinant of the hexahedron with nodes x (VTK order).
/// Each column of J is bilinear in the other two coordinates, so it is formed on the 3 x 3 grid
/// of their halves from the cell's edge vectors, and det J at the 27 points {0, 1/2, 1}^3 is one
/// triple product each.
template <class Nodes>
hex8_detail::JacobianCoefficients hex8_jacobian_coefficients(const Nodes& x) {
  // node(r, s, t) for r, s, t in {0, 1}
  const auto node = [&](int r, int s, int t) -> const Eigen::Vector3d& {
    static constexpr int kIndex[2][2][2] = {{{0, 4}, {3, 7}}, {{1, 5}, {2, 6}}};
    return x[kIndex[r][s][t]];
  };
  // Column d of J on the 3 x 3 grid of the other two coordinates (in increasing axis order).
  std::array<std::array<std::array<Eigen::Vector3d, 3>, 3>, 3> column;
  for (int d = 0; d < 3; ++d) {
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        std::array<int, 3> lo{}, hi{};
        const int u = d == 0 ? 1 : 0, v = d == 2 ? 1 : 2;
        lo[u] = hi[u] = a, lo[v] = hi[v] = b, lo[d] = 0, hi[d] = 1;
        column[d][2 * a][2 * b] = node(hi[0], hi[1], hi[2]) - node(lo[0], lo[1], lo[2]);
      }
    for (int a : {0, 2}) column[d][a][1] = 0.5 * (column[d][a][0] + column[d][a][2]);
    for (int b = 0; b < 3; ++b) column[d][1][b] = 0.5 * (column[d][0][b] + column[d][2][b]);
  }
  hex8_detail::JacobianCoefficients c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j][k] = column[0][j][k].dot(column[1][i][k].cross(column[2][i][j]));
  // Values at 0, 1/2, 1 to Bernstein coefficients, one axis at a time: b1 = 2 v(1/2) - (v0 + v1) / 2.
  for (int u = 0; u < 3; ++u)
    for (int v = 0; v < 3; ++v) c[1][u][v] = 2.0 * c[1][u][v] - 0.5 * (c[0][u][v] + c[2][u][v]);
  for (int u = 0; u < 3; ++u)
    for (int v = 0; v < 3; ++v) c[u][1][v] = 2.0 * c[u][1][v] - 0.5 * (c[u][0][v] + c[u][2][v]);
  for (int u = 0; u < 3; ++u)
    for (int v = 0; v < 3; ++v) c[u][v][1] = 2.0 * c[u][v][1] - 0.5 * (c[u][v][0] + c[u][v][2]);
  return c;
}

/// Whether the polynomial with Bernstein coefficients `coefficients` (degree 2 in each of r, s
/// and t) is positive on the unit cube. Undecided after `max_parts` parts: false. Parts are
/// halved along the first `axes` axes in turn (2: r and s only, for a polynomial constant in t).
inline bool hex8_bernstein_is_positive(const hex8_detail::JacobianCoefficients& coefficients, int max_parts,
                                       int axes = 3) {
  using hex8_detail::JacobianCoefficients;
  std::array<JacobianCoefficients, 32> stack;  // depth-first: at most one pending part per halving
  std::array<int, 32> axis_of{};
  int size = 0, parts = 0;
  stack[size] = coefficients, axis_of[size++] = 0;
  while (size > 0) {
    const JacobianCoefficients b = stack[--size];
    const int axis = axis_of[size];
    double lowest = b[0][0][0];
    for (const auto& plane : b)
      for (const auto& line : plane)
        for (double v : line) lowest = std::min(lowest, v);
    if (lowest > 0.0) continue;
    for (int r : {0, 2})
      for (int s : {0, 2})
        for (int t : {0, 2})
          if (!(b[r][s][t] > 0.0)) return false;  // the determinant itself, at a corner of the part
    if (++parts > max_parts || size + 2 > static_cast<int>(stack.size())) return false;
    hex8_detail::split(b, axis, stack[size], stack[size + 1]);
    axis_of[size] = axis_of[size + 1] = (axis + 1) % axes;
    size += 2;
  }
  return true;
}

/// Whether det J > 0 everywhere in the cell. A cell still undecided after `max_parts` parts (its
/// minimum then lies within a few parts in 10^4 of its range of zero) counts as folded: the
/// answer errs towards searching its pixels more carefully.
template <class Nodes>
bool hex8_jacobian_is_positive(const Nodes& x, int max_parts = 256) {
  return hex8_bernstein_is_positive(hex8_jacobian_coefficients(x), max_parts);
}

}  // namespace warpslice
