#pragma once
// An exact oracle for frames of any element types: for every pixel, every element is searched
// for a preimage of the pixel centre by subdividing the unit cube (which holds every reference
// cell; a sub-box can hold a preimage only if the pixel lies in the bounding box of its mapped
// corners, the maps being multilinear or affine) and polishing with Newton. compare_with_oracle
// slices a frame and counts, against it, the pixels lost, given the wrong element or given one
// outside the mesh.
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "test_meshes.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/element_registry.hpp"

namespace warpslice::testing {

template <class Element>
inline ElementNodes<Element> gather(const Mesh& mesh, std::span<const Vec3> x, std::size_t e) {
  ElementNodes<Element> nodes;
  const auto ids = mesh.element_nodes(e);
  for (int k = 0; k < Element::kNumNodes; ++k) nodes[k] = x[ids[k]];
  return nodes;
}

// Every preimage search of the oracle: reference coordinates of p in the element, inside its
// reference cell widened by `margin` (reference units), or none. Complete for the margins used
// here: a preimage lies in a sub-box whose mapped corners' bounding box holds p, every such box
// down to 1/64 of the cube is kept, and Newton from its centre converges to it.
template <class Element>
inline std::optional<Vec3> oracle_preimage(const ElementNodes<Element>& x, const Vec3& p, double margin) {
  Vec3 lo = x[0], hi = x[0];
  for (const Vec3& c : x) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) return std::nullopt;
  struct Box {
    Vec3 lo;
    double size;
  };
  std::vector<Box> boxes{{Vec3::Zero(), 1.0}}, next;
  const auto may_hold = [&](const Box& b) {
    Vec3 blo = Vec3::Constant(INFINITY), bhi = -blo;
    for (int c = 0; c < 8; ++c) {
      const Vec3 q = map_point<Element>(x, b.lo + b.size * Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
      blo = blo.cwiseMin(q), bhi = bhi.cwiseMax(q);
    }
    const double slack = 1e-9 * (bhi - blo).maxCoeff();
    return (p.array() >= blo.array() - slack).all() && (p.array() <= bhi.array() + slack).all();
  };
  while (boxes.front().size > 1.0 / 64.0) {
    next.clear();
    for (const Box& b : boxes)
      for (int c = 0; c < 8; ++c) {
        const Box child{b.lo + 0.5 * b.size * Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1), 0.5 * b.size};
        if (may_hold(child)) next.push_back(child);
      }
    if (next.empty()) return std::nullopt;
    boxes.swap(next);
  }
  for (const Box& b : boxes) {
    Vec3 xi = b.lo + Vec3::Constant(0.5 * b.size);
    for (int it = 0; it < 40; ++it) {
      const Vec3 r = map_point<Element>(x, xi) - p;
      const Eigen::Matrix3d j = map_jacobian<Element>(x, xi);
      if (!(std::abs(j.determinant()) > 0.0)) break;
      const Vec3 step = j.inverse() * r;
      xi -= step;
      if (step.cwiseAbs().maxCoeff() < 1e-14) break;
    }
    if ((map_point<Element>(x, xi) - p).norm() < 1e-10 && Element::contains(xi, margin)) return xi;
  }
  return std::nullopt;
}

// Smallest Jacobian determinant on a grid of 1/8 steps over the reference cell (a pyramid's below
// its apex, where it vanishes by construction).
template <class Element>
inline double sampled_min_jacobian(const ElementNodes<Element>& x) {
  double lowest = INFINITY;
  const int top = requires { Element::kApex; }
  ? 7 : 8;
  for (int a = 0; a <= 8; ++a)
    for (int b = 0; b <= 8; ++b)
      for (int c = 0; c <= top; ++c) {
        const Vec3 xi = Vec3(a, b, c) / 8.0;
        if (Element::contains(xi)) lowest = std::min(lowest, map_jacobian<Element>(x, xi).determinant());
      }
  return lowest;
}

// The same for element e of a mesh of any types, at nodes x.
inline std::optional<Vec3> preimage_in(const Mesh& mesh, std::span<const Vec3> x, std::size_t e, const Vec3& p,
                                       double margin) {
  return visit_element(mesh.element_type(e), [&](auto element) {
    using Element = decltype(element);
    return oracle_preimage<Element>(gather<Element>(mesh, x, e), p, margin);
  });
}
inline Vec3 point_in(const Mesh& mesh, std::span<const Vec3> x, std::size_t e, const Vec3& xi) {
  return visit_element(mesh.element_type(e), [&](auto element) {
    using Element = decltype(element);
    return map_point<Element>(gather<Element>(mesh, x, e), xi);
  });
}
inline double min_jacobian_of(const Mesh& mesh, std::span<const Vec3> x, std::size_t e) {
  return visit_element(mesh.element_type(e), [&](auto element) {
    using Element = decltype(element);
    return sampled_min_jacobian<Element>(gather<Element>(mesh, x, e));
  });
}
inline bool strictly_inside(const Mesh& mesh, std::size_t e, const Vec3& xi) {
  return visit_element(mesh.element_type(e), [&](auto element) { return decltype(element)::contains(xi, -1e-7); });
}

// A structured box of cubes with every node moved: a uniform random shift of up to `jitter` of
// the cell per axis and a smooth swirl about the box's axis, so boundary faces curve too.
inline std::vector<Vec3> distorted(const Mesh& mesh, double cell, double jitter, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * cell, jitter * cell);
  const auto [lo, hi] = mesh.rest_bounds();
  const Vec3 centre = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).maxCoeff();
  std::vector<Vec3> x;
  for (const Vec3& X : mesh.rest_nodes()) {
    const Vec3 d = X - centre;
    const double angle = 0.25 * std::sin(3.14159 * d.z() / radius);
    const double c = std::cos(angle), s = std::sin(angle);
    x.push_back(centre + Vec3(c * d.x() - s * d.y(), s * d.x() + c * d.y(), d.z()) + Vec3(u(rng), u(rng), u(rng)));
  }
  return x;
}

struct OracleComparison {
  std::int64_t inside = 0;         // pixels the oracle puts strictly inside an element
  std::int64_t missed = 0;         // of those, left outside (or unresolved) by the slicer
  std::int64_t wrong_element = 0;  // given an element that does not hold them
  std::int64_t outside_given = 0;  // given an element though the oracle finds none, even widened
  std::int64_t folded_cut = 0;     // cut elements with a non-positive sampled Jacobian
  std::int64_t inverted_reported = 0;
  std::int64_t unresolved = 0;
  std::int64_t hull_pixels = 0;  // pixels found outside every corner section
};

inline OracleComparison compare_with_oracle(const Mesh& mesh, std::span<const Vec3> x, const ImagePlane& plane) {
  const Volume volume = random_volume_over(mesh, 9);
  Slicer slicer(mesh, volume);
  SliceOptions options;
  options.element_ids = options.rest_points = true;
  SliceImage image;
  const SliceStats stats = slicer.slice(plane, x, options, image);
  OracleComparison c;
  c.inverted_reported = stats.inverted_elements;
  c.unresolved = stats.unresolved_pixels;
  c.hull_pixels = stats.hull_pixels;
  const Vec3 normal = plane.normal();
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    double dlo = INFINITY, dhi = -INFINITY;
    for (const std::int32_t n : mesh.element_nodes(e))
      dlo = std::min(dlo, (x[n] - plane.origin).dot(normal)), dhi = std::max(dhi, (x[n] - plane.origin).dot(normal));
    if (dlo < 0.0 && dhi > 0.0 && min_jacobian_of(mesh, x, e) <= 0.0) ++c.folded_cut;
  }
  const std::int64_t w = plane.size[0];
  for (std::int64_t j = 0; j < plane.size[1]; ++j)
    for (std::int64_t i = 0; i < w; ++i) {
      const Vec3 p = plane.pixel_centre(double(i), double(j));
      const std::int64_t k = j * w + i;
      const std::int32_t id = image.element_ids[static_cast<std::size_t>(k)];
      if (id >= 0) {
        // The rest point must map, through the element's rest and deformed maps, onto the pixel:
        // checked forwards, so that a folded cell's other preimage counts as well.
        const Vec3 got = Eigen::Map<const Vec3>(&image.rest_points[static_cast<std::size_t>(3 * k)]);
        const auto element = static_cast<std::size_t>(id);
        const std::optional<Vec3> xi = preimage_in(mesh, mesh.rest_nodes(), element, got, 1e-6);
        const bool holds = xi && (point_in(mesh, x, element, *xi) - p).norm() < 1e-7;
        if (!holds) {
          ++c.wrong_element;
          ADD_FAILURE() << "pixel (" << i << ", " << j << ") given element " << id << " that does not hold it";
        }
      }
      bool strictly = false, loosely = false;
      std::size_t holder = 0;
      for (std::size_t e = 0; e < mesh.num_elements() && !strictly; ++e) {
        const std::optional<Vec3> xi = preimage_in(mesh, x, e, p, 1e-7);
        if (!xi) continue;
        loosely = true;
        strictly = strictly_inside(mesh, e, *xi);
        holder = e;
      }
      if (strictly) {
        ++c.inside;
        if (id < 0) {
          ++c.missed;
          if (c.missed <= 5)
            ADD_FAILURE() << "pixel (" << i << ", " << j << ") inside the mesh was left with id " << id << "; element "
                          << holder << " holds it (smallest sampled Jacobian " << min_jacobian_of(mesh, x, holder)
                          << ")";
        }
      } else if (!loosely && id >= 0) {
        ++c.outside_given;
      }
    }
  return c;
}

}  // namespace warpslice::testing
