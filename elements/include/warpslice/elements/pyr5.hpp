#pragma once
// Linear pyramid (VTK_PYRAMID): quadrilateral base 0-1-2-3, whose normal (right-hand rule)
// points at apex 4. VTK's shape functions: the trilinear hexahedron on the unit cube with its top
// face collapsed into the apex,
//     N0..3 = the base's bilinear functions of (r, s) times (1 - t),   N4 = t,
// so x(r, s, t) = (1 - t) B(r, s) + t x4: straight segments from the bilinear base to the apex.
// The four triangular faces stay flat however the nodes move; only the base can curve. The
// Jacobian determinant is (1 - t)^2 q(r, s): zero at the apex (where r and s lose their meaning),
// and the pyramid is valid when q > 0 on the base square (jacobian_positivity.hpp).
#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "warpslice/elements/element_type.hpp"
#include "warpslice/elements/quadrature.hpp"

namespace warpslice {

struct Pyr5 {
  static constexpr ElementType kType = ElementType::Pyr5;
  static constexpr const char* kName = "pyramid";
  static constexpr const char* kPlural = "pyramids";
  using CornerElement = Pyr5;
  /// Its base curves once deformed, and the map is not affine along the segments to the apex.
  static constexpr PixelMapping kPixelMapping = PixelMapping::PerPixel;
  static constexpr int kNumNodes = 5;
  static constexpr int kNumCorners = 5;
  static constexpr int kNumEdges = 8;
  static constexpr int kNumFaces = 5;
  static constexpr int kMaxFaceCorners = 4;
  static constexpr int kVtkCellType = 14;
  /// Trilinear on the cube: the image of a parametric box lies in the hull of its mapped corners.
  static constexpr bool kMultilinear = true;
  static constexpr bool kAffine = false;
  static constexpr bool kReferenceCube = true;
  /// The corner where the Jacobian vanishes by construction (the collapsed top face).
  static constexpr int kApex = 4;
  /// The hexahedron it collapses: node of each of the hexahedron's corners (VTK order).
  static constexpr std::array<int, 8> kHexNodes{0, 1, 2, 3, 4, 4, 4, 4};

  /// Corner k at (r, s, t) = kCorners[k]; the apex is the whole face t = 1, listed at its middle.
  static constexpr std::array<std::array<double, 3>, kNumCorners> kCorners{
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}}};

  /// (r, s) swapped: base corners 1 and 3 exchanged, which reverses the orientation.
  static constexpr std::array<int, kNumNodes> kMirror{0, 3, 2, 1, 4};

  /// Edges as corner pairs, in VTK's edge order: the base, then the four to the apex.
  static constexpr std::array<std::array<int, 2>, kNumEdges> kEdges{
      {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 4}, {1, 4}, {2, 4}, {3, 4}}};

  /// VTK's faces (base t = 0, then s = 0, r = 1, s = 1, r = 0), corners ordered so that the
  /// normal points outwards for a positive pyramid; -1 pads the triangles.
  static constexpr std::array<std::array<int, kMaxFaceCorners>, kNumFaces> kFaces{
      {{0, 3, 2, 1}, {0, 1, 4, -1}, {1, 2, 4, -1}, {2, 3, 4, -1}, {3, 0, 4, -1}}};
  static constexpr std::array<int, kNumFaces> kFaceSizes{4, 3, 3, 3, 3};

  /// Face f as the edges (indices into kEdges) around it, in the order of kFaces.
  static constexpr std::array<std::array<int, kMaxFaceCorners>, kNumFaces> kFaceEdges{
      {{3, 2, 1, 0}, {0, 5, 4, -1}, {1, 6, 5, -1}, {2, 7, 6, -1}, {3, 4, 7, -1}}};

  static Eigen::Matrix<double, 5, 1> shape_functions(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2], R = 1.0 - r, S = 1.0 - s, T = 1.0 - t;
    Eigen::Matrix<double, 5, 1> n;
    n << R * S * T, r * S * T, r * s * T, R * s * T, t;
    return n;
  }

  /// dN_k/dxi_d as a 5 by 3 matrix.
  static Eigen::Matrix<double, 5, 3> shape_gradients(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2], R = 1.0 - r, S = 1.0 - s, T = 1.0 - t;
    Eigen::Matrix<double, 5, 3> g;
    g << -S * T, -R * T, -R * S,  //
        S * T, -r * T, -r * S,    //
        s * T, r * T, -r * s,     //
        -s * T, R * T, -R * s,    //
        0.0, 0.0, 1.0;
    return g;
  }

  /// Whether xi lies in the parametric cube, with a margin of `tolerance`.
  static bool contains(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    return (xi.array() >= -tolerance).all() && (xi.array() <= 1.0 + tolerance).all();
  }
  /// The face through which xi has left the pyramid (the most violated coordinate), or -1 inside.
  /// Beyond the apex (t > 1) lies no face of the pyramid: the side face towards which (r, s)
  /// leans furthest stands for it.
  static int exit_face(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    // Faces of r < 0, r > 1, s < 0, s > 1 and t < 0.
    static constexpr std::array<int, 5> kFaceOfBound{4, 2, 1, 3, 0};
    const std::array<double, 5> violation{-xi[0], xi[0] - 1.0, -xi[1], xi[1] - 1.0, -xi[2]};
    int face = -1;
    double worst = tolerance;
    for (std::size_t b = 0; b < violation.size(); ++b)
      if (violation[b] > worst) worst = violation[b], face = kFaceOfBound[b];
    if (xi[2] - 1.0 > worst) {
      const double dr = xi[0] - 0.5, ds = xi[1] - 0.5;
      face = std::abs(dr) >= std::abs(ds) ? (dr < 0.0 ? 4 : 2) : (ds < 0.0 ? 1 : 3);
    }
    return face;
  }
  /// The centroid of the pyramid: on its axis, a quarter of the way from the base to the apex.
  static Eigen::Vector3d centroid() { return {0.5, 0.5, 0.25}; }
  /// Volume of the parametric cube (the quadrature weights' sum).
  static constexpr double kReferenceVolume = 1.0;

  /// 2 x 2 x 2 Gauss points on the cube, as for the hexahedron it collapses: exact for the patch
  /// test (the cofactors of J times the shape gradients are of degree 3 at most in each
  /// coordinate) and they stay clear of the apex, where the gradients are undefined.
  static const std::array<QuadraturePoint, 8>& quadrature() {
    static const std::array<QuadraturePoint, 8> points = [] {
      std::array<QuadraturePoint, 8> q{};
      const double a = 0.5 - 0.5 / std::sqrt(3.0), b = 0.5 + 0.5 / std::sqrt(3.0);
      for (int k = 0; k < 8; ++k)
        q[static_cast<std::size_t>(k)] = {Eigen::Vector3d(k & 1 ? b : a, k & 2 ? b : a, k & 4 ? b : a), 0.125};
      return q;
    }();
    return points;
  }
};

}  // namespace warpslice
