#pragma once
// Linear wedge (triangular prism, VTK_WEDGE): node order, edge and face tables in VTK's order,
// shape functions on the reference prism (triangle r, s >= 0, r + s <= 1, times t in [0, 1]),
// and a 3 x 2 point rule.
//
// VTK orders a wedge so that the normal of triangle 0-1-2 (right-hand rule) points away from
// triangle 3-4-5, where Gmsh, Exodus and most solvers point it towards 3-4-5. The reference
// corners below put corner 1 on the s axis and corner 2 on the r axis, so that a wedge in VTK's
// order has a positive Jacobian; a wedge in Gmsh's order is its mirror (corners 1 and 2, 4 and 5
// swapped), which the mesh reorients and the Gmsh reader permutes.
#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "warpslice/elements/element_type.hpp"
#include "warpslice/elements/quadrature.hpp"

namespace warpslice {

struct Wedge6 {
  static constexpr ElementType kType = ElementType::Wedge6;
  static constexpr const char* kName = "wedge";
  static constexpr const char* kPlural = "wedges";
  using CornerElement = Wedge6;
  /// Its three quadrilateral faces curve once deformed: no affine map holds a section.
  static constexpr PixelMapping kPixelMapping = PixelMapping::PerPixel;
  static constexpr int kNumNodes = 6;
  static constexpr int kNumCorners = 6;
  static constexpr int kNumEdges = 9;
  static constexpr int kNumFaces = 5;
  static constexpr int kMaxFaceCorners = 4;
  static constexpr int kVtkCellType = 13;
  /// The map has no rs term: it is linear in each of r, s and t, so the image of any parametric
  /// box lies in the convex hull of its mapped corners (the bracketing search searches the
  /// unit cube, which holds the prism).
  static constexpr bool kMultilinear = true;
  static constexpr bool kAffine = false;
  static constexpr bool kReferenceCube = false;

  /// Corner k sits at (r, s, t) = kCorners[k]: triangle 0-1-2 at t = 0, 3-4-5 above it.
  static constexpr std::array<std::array<int, 3>, kNumCorners> kCorners{
      {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 1}, {1, 0, 1}}};

  /// (r, s) swapped: corners 1 and 2, 4 and 5 exchanged (VTK's order to Gmsh's and back).
  static constexpr std::array<int, kNumNodes> kMirror{0, 2, 1, 3, 5, 4};

  /// Edges as corner pairs, in VTK's edge order: the two triangles, then the three upright edges.
  static constexpr std::array<std::array<int, 2>, kNumEdges> kEdges{
      {{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5}, {5, 3}, {0, 3}, {1, 4}, {2, 5}}};

  /// VTK's faces (t = 0, t = 1, r = 0, r + s = 1, s = 0), corners ordered so that the normal
  /// points outwards for a positive wedge; -1 pads the triangles.
  static constexpr std::array<std::array<int, kMaxFaceCorners>, kNumFaces> kFaces{
      {{0, 1, 2, -1}, {3, 5, 4, -1}, {0, 3, 4, 1}, {1, 4, 5, 2}, {2, 5, 3, 0}}};
  static constexpr std::array<int, kNumFaces> kFaceSizes{3, 3, 4, 4, 4};

  /// Face f as the edges (indices into kEdges) around it, in the order of kFaces.
  static constexpr std::array<std::array<int, kMaxFaceCorners>, kNumFaces> kFaceEdges{
      {{0, 1, 2, -1}, {5, 4, 3, -1}, {6, 3, 7, 0}, {7, 4, 8, 1}, {8, 5, 6, 2}}};

  static Eigen::Matrix<double, 6, 1> shape_functions(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2], l = 1.0 - r - s, T = 1.0 - t;
    Eigen::Matrix<double, 6, 1> n;
    n << l * T, s * T, r * T, l * t, s * t, r * t;
    return n;
  }

  /// dN_k/dxi_d as a 6 by 3 matrix.
  static Eigen::Matrix<double, 6, 3> shape_gradients(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2], l = 1.0 - r - s, T = 1.0 - t;
    Eigen::Matrix<double, 6, 3> g;
    g << -T, -T, -l,  //
        0.0, T, -s,   //
        T, 0.0, -r,   //
        -t, -t, l,    //
        0.0, t, s,    //
        t, 0.0, r;
    return g;
  }

  /// Whether xi lies in the reference prism, with a margin of `tolerance`.
  static bool contains(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    return xi[0] >= -tolerance && xi[1] >= -tolerance && 1.0 - xi[0] - xi[1] >= -tolerance && xi[2] >= -tolerance &&
           xi[2] <= 1.0 + tolerance;
  }
  /// The face through which xi has left the prism (its most violated bound), or -1 inside.
  static int exit_face(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    // Bounds in face order: t >= 0, t <= 1, r >= 0, r + s <= 1, s >= 0.
    const std::array<double, kNumFaces> violation{-xi[2], xi[2] - 1.0, -xi[0], xi[0] + xi[1] - 1.0, -xi[1]};
    int face = -1;
    double worst = tolerance;
    for (int f = 0; f < kNumFaces; ++f)
      if (violation[static_cast<std::size_t>(f)] > worst) worst = violation[static_cast<std::size_t>(f)], face = f;
    return face;
  }
  static Eigen::Vector3d centroid() { return {1.0 / 3.0, 1.0 / 3.0, 0.5}; }
  /// Volume of the reference prism.
  static constexpr double kReferenceVolume = 0.5;

  /// The triangle's three-point rule (degree 2) times the 2-point Gauss rule (degree 3): exact
  /// for the wedge's stiffness on a right prism, and for the patch test on any wedge.
  static const std::array<QuadraturePoint, 6>& quadrature() {
    static const std::array<QuadraturePoint, 6> points = [] {
      std::array<QuadraturePoint, 6> q{};
      const double a = 0.5 - 0.5 / std::sqrt(3.0), b = 0.5 + 0.5 / std::sqrt(3.0);
      const std::array<std::array<double, 2>, 3> triangle{
          {{1.0 / 6.0, 1.0 / 6.0}, {2.0 / 3.0, 1.0 / 6.0}, {1.0 / 6.0, 2.0 / 3.0}}};
      for (int k = 0; k < 6; ++k) {
        const auto& p = triangle[static_cast<std::size_t>(k % 3)];
        q[static_cast<std::size_t>(k)] = {Eigen::Vector3d(p[0], p[1], k < 3 ? a : b), 1.0 / 12.0};
      }
      return q;
    }();
    return points;
  }
};

}  // namespace warpslice
