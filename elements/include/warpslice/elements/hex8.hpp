#pragma once
// Trilinear hexahedron: node order, edge and face tables (VTK_HEXAHEDRON order), shape functions
// on the parametric cube [0, 1]^3 (VTK's), and the 2 x 2 x 2 Gauss rule.
#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "warpslice/elements/element_type.hpp"
#include "warpslice/elements/quadrature.hpp"

namespace warpslice {

struct Hex8 {
  static constexpr ElementType kType = ElementType::Hex8;
  static constexpr const char* kName = "hexahedron";
  static constexpr const char* kPlural = "hexahedra";
  using CornerElement = Hex8;
  /// Faces curve once deformed: no affine map holds a section.
  static constexpr PixelMapping kPixelMapping = PixelMapping::PerPixel;
  static constexpr int kNumNodes = 8;
  static constexpr int kNumCorners = 8;
  static constexpr int kNumEdges = 12;
  static constexpr int kNumFaces = 6;
  static constexpr int kMaxFaceCorners = 4;
  static constexpr int kVtkCellType = 12;
  /// The map is trilinear: the image of any parametric sub-box lies in the convex hull of its
  /// mapped corners (what the bracketing inverse map relies on).
  static constexpr bool kMultilinear = true;
  static constexpr bool kAffine = false;
  static constexpr bool kReferenceCube = true;

  /// Corner k sits at parametric (r, s, t) = kCorners[k]: bottom face 0-1-2-3, top 4-5-6-7 above it.
  static constexpr std::array<std::array<int, 3>, kNumCorners> kCorners{
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};

  /// (r, s, t) -> (s, r, t): corners 1 and 3, 5 and 7 swapped, reverses the orientation.
  static constexpr std::array<int, kNumNodes> kMirror{0, 3, 2, 1, 4, 7, 6, 5};

  /// Edges as corner pairs, in VTK's edge order.
  static constexpr std::array<std::array<int, 2>, kNumEdges> kEdges{
      {{0, 1}, {1, 2}, {3, 2}, {0, 3}, {4, 5}, {5, 6}, {7, 6}, {4, 7}, {0, 4}, {1, 5}, {3, 7}, {2, 6}}};

  /// VTK's faces (r = 0, r = 1, s = 0, s = 1, t = 0, t = 1), corners ordered so that the normal
  /// points outwards for a positively oriented hexahedron.
  static constexpr std::array<std::array<int, kMaxFaceCorners>, kNumFaces> kFaces{
      {{0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 3, 2, 1}, {4, 5, 6, 7}}};
  static constexpr std::array<int, kNumFaces> kFaceSizes{4, 4, 4, 4, 4, 4};

  /// Face f as the four edges (indices into kEdges) around it, in the order of kFaces.
  static constexpr std::array<std::array<int, 4>, kNumFaces> kFaceEdges{
      {{8, 7, 10, 3}, {1, 11, 5, 9}, {0, 9, 4, 8}, {10, 6, 11, 2}, {3, 2, 1, 0}, {4, 5, 6, 7}}};

  // Written out (not looped over kCorners): the slicer evaluates these several times per pixel.
  static Eigen::Matrix<double, 8, 1> shape_functions(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2], R = 1.0 - r, S = 1.0 - s, T = 1.0 - t;
    Eigen::Matrix<double, 8, 1> n;
    n << R * S * T, r * S * T, r * s * T, R * s * T, R * S * t, r * S * t, r * s * t, R * s * t;
    return n;
  }

  /// dN_k/dxi_d as an 8 by 3 matrix.
  static Eigen::Matrix<double, 8, 3> shape_gradients(const Eigen::Vector3d& xi) {
    const double r = xi[0], s = xi[1], t = xi[2], R = 1.0 - r, S = 1.0 - s, T = 1.0 - t;
    Eigen::Matrix<double, 8, 3> g;
    g << -S * T, -R * T, -R * S,  //
        S * T, -r * T, -r * S,    //
        s * T, r * T, -r * s,     //
        -s * T, R * T, -R * s,    //
        -S * t, -R * t, R * S,    //
        S * t, -r * t, r * S,     //
        s * t, r * t, r * s,      //
        -s * t, R * t, R * s;
    return g;
  }

  /// Whether xi lies in the parametric cube, with a margin of `tolerance`.
  static bool contains(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    return (xi.array() >= -tolerance).all() && (xi.array() <= 1.0 + tolerance).all();
  }
  /// The face through which xi has left the cube (the most violated coordinate), or -1 inside.
  static int exit_face(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    int face = -1;
    double worst = tolerance;
    for (int d = 0; d < 3; ++d) {
      if (-xi[d] > worst) worst = -xi[d], face = 2 * d;
      if (xi[d] - 1.0 > worst) worst = xi[d] - 1.0, face = 2 * d + 1;
    }
    return face;
  }
  static Eigen::Vector3d centroid() { return Eigen::Vector3d::Constant(0.5); }
  /// Volume of the parametric cube.
  static constexpr double kReferenceVolume = 1.0;

  /// 2 x 2 x 2 Gauss points: exact for the trilinear element's stiffness on parallelepipeds.
  static const std::array<QuadraturePoint, 8>& quadrature() {
    static const std::array<QuadraturePoint, 8> points = [] {
      std::array<QuadraturePoint, 8> q{};
      const double a = 0.5 - 0.5 / std::sqrt(3.0), b = 0.5 + 0.5 / std::sqrt(3.0);
      for (int k = 0; k < 8; ++k)
        q[k] = {Eigen::Vector3d(kCorners[k][0] ? b : a, kCorners[k][1] ? b : a, kCorners[k][2] ? b : a), 0.125};
      return q;
    }();
    return points;
  }
};

}  // namespace warpslice
