#pragma once
// Quadratic (10-node) tetrahedron in VTK_QUADRATIC_TETRA order: corners 0-3 as Tet4, then one
// node on each edge of Tet4::kEdges ((0,1), (1,2), (0,2), (0,3), (1,3), (2,3)). The slicer cuts
// it by its corners (the tables below are the corner tet's); the shape functions, quadrature and
// inverse map are the curved element's.
#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "warpslice/elements/quadrature.hpp"
#include "warpslice/elements/tet4.hpp"

namespace warpslice {

struct Tet10 {
  static constexpr ElementType kType = ElementType::Tet10;
  static constexpr const char* kName = "10-node tet";
  static constexpr const char* kPlural = "10-node tets";
  using CornerElement = Tet4;
  /// By the corner tet's affine map (the paper's rule), or through the curved map when asked.
  static constexpr PixelMapping kPixelMapping = PixelMapping::AffineOrPerPixel;
  static constexpr int kNumNodes = 10;
  static constexpr int kNumCorners = 4;
  static constexpr int kNumEdges = 6;
  static constexpr int kNumFaces = 4;
  static constexpr int kMaxFaceCorners = 3;  // corner nodes of a face
  static constexpr int kVtkCellType = 24;
  /// The map is quadratic: sub-boxes do not bracket it by their corners.
  static constexpr bool kMultilinear = false;
  static constexpr bool kAffine = false;
  static constexpr bool kReferenceCube = false;

  static constexpr auto kCorners = Tet4::kCorners;
  /// Corners 1 and 2 swapped, and with them the nodes on edges (0,1) and (0,2), (1,3) and (2,3).
  static constexpr std::array<int, kNumNodes> kMirror{0, 2, 1, 3, 6, 5, 4, 7, 9, 8};

  static constexpr auto kEdges = Tet4::kEdges;
  static constexpr auto kFaces = Tet4::kFaces;
  static constexpr auto kFaceSizes = Tet4::kFaceSizes;
  static constexpr auto kFaceEdges = Tet4::kFaceEdges;
  /// The mid-edge node on edge e of kEdges.
  static constexpr int mid_edge_node(int e) { return 4 + e; }

  /// Reference coordinates xi are the barycentric coordinates of corners 1..3.
  static Eigen::Matrix<double, 10, 1> shape_functions(const Eigen::Vector3d& xi) {
    const Eigen::Vector4d l = Tet4::shape_functions(xi);
    Eigen::Matrix<double, 10, 1> n;
    for (int k = 0; k < 4; ++k) n[k] = l[k] * (2.0 * l[k] - 1.0);
    for (int e = 0; e < 6; ++e) n[4 + e] = 4.0 * l[kEdges[e][0]] * l[kEdges[e][1]];
    return n;
  }

  /// dN_k/dxi_d as a 10 by 3 matrix.
  static Eigen::Matrix<double, 10, 3> shape_gradients(const Eigen::Vector3d& xi) {
    const Eigen::Vector4d l = Tet4::shape_functions(xi);
    const Eigen::Matrix<double, 4, 3> dl = Tet4::shape_gradients();
    Eigen::Matrix<double, 10, 3> g;
    for (int k = 0; k < 4; ++k) g.row(k) = (4.0 * l[k] - 1.0) * dl.row(k);
    for (int e = 0; e < 6; ++e) {
      const int a = kEdges[e][0], b = kEdges[e][1];
      g.row(4 + e) = 4.0 * (l[a] * dl.row(b) + l[b] * dl.row(a));
    }
    return g;
  }

  static bool contains(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    return (Tet4::shape_functions(xi).array() >= -tolerance).all();
  }
  static int exit_face(const Eigen::Vector3d& xi, double tolerance = 0.0) { return Tet4::exit_face(xi, tolerance); }
  static Eigen::Vector3d centroid() { return Eigen::Vector3d::Constant(0.25); }
  static constexpr double kReferenceVolume = 1.0 / 6.0;

  /// Degree 3 (18 points, all weights positive): Gauss-Legendre 3 x 3 x 2 on the cube collapsed
  /// onto the tet, x = a, y = b (1 - a), z = c (1 - a)(1 - b). Degree 2 would do for the stiffness
  /// of a straight-sided element; a curved one needs degree 3 (adj(J) grad N) to pass the patch test.
  static const std::array<QuadraturePoint, 18>& quadrature() {
    static const std::array<QuadraturePoint, 18> points = [] {
      const double g3 = std::sqrt(0.6) / 2.0, g2 = 0.5 / std::sqrt(3.0);
      const std::array<double, 3> x3{0.5 - g3, 0.5, 0.5 + g3}, w3{5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};
      const std::array<double, 2> x2{0.5 - g2, 0.5 + g2};
      std::array<QuadraturePoint, 18> q{};
      int k = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          for (int l = 0; l < 2; ++l) {
            const double a = x3[i], b = x3[j], c = x2[l];
            q[k++] = {Eigen::Vector3d(a, b * (1 - a), c * (1 - a) * (1 - b)),
                      w3[i] * w3[j] * 0.5 * (1 - a) * (1 - a) * (1 - b)};
          }
      return q;
    }();
    return points;
  }
};

}  // namespace warpslice
