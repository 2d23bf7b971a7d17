#pragma once
// Whether an element's map is one-to-one: its Jacobian determinant positive over the whole
// element, decided exactly (up to rounding) rather than at sample points, for the element types
// whose pixels are mapped one by one (PixelMapping::PerPixel). A per-pixel type without an
// entry here is a compile error where the mesh or the slicer asks.
//   Hex8:   27 Bernstein coefficients and subdivision (hex8_jacobian.hpp).
//   Wedge6: det J is linear in (r, s) and quadratic in t, so on every line t = const it takes
//           its minimum at a corner of the triangle: positive iff each of the three quadratics
//           along the upright edges is positive on [0, 1], which their values at 0, 1 and the
//           vertex decide.
//   Pyr5:   det J = (1 - t)^2 q(r, s): q is biquadratic, and its 9 Bernstein coefficients are
//           those of the collapsed hexahedron's det J at t = 0; positive iff q > 0 on the base
//           square (zero at the apex by construction).
#include <algorithm>
#include <array>

#include <Eigen/Dense>

#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/hex8_jacobian.hpp"
#include "warpslice/elements/pyr5.hpp"
#include "warpslice/elements/wedge6.hpp"

namespace warpslice {

template <class Element>
struct JacobianPositivity;

template <>
struct JacobianPositivity<Hex8> {
  static bool positive(const ElementNodes<Hex8>& x, int max_parts) { return hex8_jacobian_is_positive(x, max_parts); }
};

template <>
struct JacobianPositivity<Wedge6> {
  static bool positive(const ElementNodes<Wedge6>& x, int /*max_parts*/) {
    // Columns of J: dx/dr and dx/ds are linear in t, dx/dt is constant along an upright edge.
    for (int corner = 0; corner < 3; ++corner) {
      const auto det = [&](double t) {
        const Eigen::Vector3d xi(Wedge6::kCorners[static_cast<std::size_t>(corner)][0],
                                 Wedge6::kCorners[static_cast<std::size_t>(corner)][1], t);
        return map_jacobian<Wedge6>(x, xi).determinant();
      };
      const double d0 = det(0.0), d_half = det(0.5), d1 = det(1.0);
      if (!(d0 > 0.0) || !(d1 > 0.0)) return false;
      // d(t) = d0 + b t + a t^2 through the three values; its vertex, if a minimum inside.
      const double a = 2.0 * (d0 + d1) - 4.0 * d_half, b = d1 - d0 - a;
      if (a > 0.0) {
        const double vertex = -b / (2.0 * a);
        if (vertex > 0.0 && vertex < 1.0 && !(d0 + vertex * (b + vertex * a) > 0.0)) return false;
      }
    }
    return true;
  }
};

template <>
struct JacobianPositivity<Pyr5> {
  static bool positive(const ElementNodes<Pyr5>& x, int max_parts) {
    std::array<Eigen::Vector3d, 8> hex;
    for (int k = 0; k < 8; ++k)
      hex[static_cast<std::size_t>(k)] = x[static_cast<std::size_t>(Pyr5::kHexNodes[static_cast<std::size_t>(k)])];
    hex8_detail::JacobianCoefficients q = hex8_jacobian_coefficients(hex);
    // q does not depend on t: every layer is the one at t = 0, and only r and s are halved.
    for (auto& plane : q)
      for (auto& line : plane) line[1] = line[2] = line[0];
    return hex8_bernstein_is_positive(q, max_parts, 2);
  }
};

/// Whether det J > 0 everywhere in the element (a pyramid: everywhere but at its apex). A cell
/// still undecided after `max_parts` parts counts as not positive.
template <class Element>
bool jacobian_is_positive(const ElementNodes<Element>& x, int max_parts = 256) {
  return JacobianPositivity<Element>::positive(x, max_parts);
}

}  // namespace warpslice
