#pragma once
// Linear tetrahedron: node order, edge and face tables (VTK_TETRA order), shape functions.
#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "warpslice/elements/element_type.hpp"
#include "warpslice/elements/quadrature.hpp"

namespace warpslice {

struct Tet4 {
  static constexpr ElementType kType = ElementType::Tet4;
  static constexpr const char* kName = "linear tet";
  static constexpr const char* kPlural = "linear tets";
  using CornerElement = Tet4;
  static constexpr PixelMapping kPixelMapping = PixelMapping::Affine;
  static constexpr int kNumNodes = 4;
  static constexpr int kNumCorners = 4;
  static constexpr int kNumEdges = 6;
  static constexpr int kNumFaces = 4;
  static constexpr int kMaxFaceCorners = 3;
  static constexpr int kVtkCellType = 10;
  /// The map is affine: the inverse map is one solve.
  static constexpr bool kMultilinear = true;
  static constexpr bool kAffine = true;
  static constexpr bool kReferenceCube = false;

  /// Corner k at reference coordinates kCorners[k] (the barycentric coordinates of corners 1..3).
  static constexpr std::array<std::array<int, 3>, kNumCorners> kCorners{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  /// Swapping corners 1 and 2 reverses the orientation.
  static constexpr std::array<int, kNumNodes> kMirror{0, 2, 1, 3};

  /// Edges as corner pairs, in VTK's edge order.
  static constexpr std::array<std::array<int, 2>, kNumEdges> kEdges{{{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}}};

  /// Face f is opposite corner f; corners ordered so the normal points outwards for a positively
  /// oriented tet (det[x1-x0, x2-x0, x3-x0] > 0).
  static constexpr std::array<std::array<int, kMaxFaceCorners>, kNumFaces> kFaces{
      {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
  static constexpr std::array<int, kNumFaces> kFaceSizes{3, 3, 3, 3};

  /// Face f as the three edges (indices into kEdges) that bound it.
  static constexpr std::array<std::array<int, 3>, kNumFaces> kFaceEdges{{{1, 5, 4}, {3, 5, 2}, {0, 4, 3}, {2, 1, 0}}};

  /// Shape functions at reference coordinates xi (the barycentric coordinates of corners 1..3).
  static Eigen::Vector4d shape_functions(const Eigen::Vector3d& xi) {
    return {1.0 - xi.x() - xi.y() - xi.z(), xi.x(), xi.y(), xi.z()};
  }

  /// dN_k/dxi_d as a 4 by 3 matrix (constant over the element).
  static Eigen::Matrix<double, 4, 3> shape_gradients() {
    Eigen::Matrix<double, 4, 3> g;
    g << -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    return g;
  }

  static Eigen::Matrix<double, 4, 3> shape_gradients(const Eigen::Vector3d& /*xi*/) { return shape_gradients(); }
  static bool contains(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    return (shape_functions(xi).array() >= -tolerance).all();
  }
  /// The face (opposite the corner of the most negative barycentric coordinate) through which xi
  /// has left the tet, or -1 inside.
  static int exit_face(const Eigen::Vector3d& xi, double tolerance = 0.0) {
    const Eigen::Vector4d l = shape_functions(xi);
    Eigen::Index corner = 0;
    return l.minCoeff(&corner) < -tolerance ? static_cast<int>(corner) : -1;
  }
  static Eigen::Vector3d centroid() { return Eigen::Vector3d::Constant(0.25); }
  static constexpr double kReferenceVolume = 1.0 / 6.0;
  /// One point at the centroid: exact, the gradients are constant.
  static const std::array<QuadraturePoint, 1>& quadrature() {
    static const std::array<QuadraturePoint, 1> points{{{Eigen::Vector3d::Constant(0.25), 1.0 / 6.0}}};
    return points;
  }

  /// Six times the signed volume of the tet (x0, x1, x2, x3).
  static double six_signed_volume(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                                  const Eigen::Vector3d& x3) {
    return (x1 - x0).cross(x2 - x0).dot(x3 - x0);
  }

  /// Gradients of the four shape functions in world coordinates (rows), for rest corners x0..x3.
  static Eigen::Matrix<double, 4, 3> world_gradients(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                                                     const Eigen::Vector3d& x2, const Eigen::Vector3d& x3) {
    Eigen::Matrix3d dm;
    dm << x1 - x0, x2 - x0, x3 - x0;
    return shape_gradients() * dm.inverse();
  }

  /// Small-strain isotropic stiffness (12 x 12, node-major: u0x u0y u0z u1x ...) with Lame
  /// parameters lambda and mu: K_ab = V (lambda g_a g_b^T + mu g_b g_a^T + mu (g_a . g_b) I).
  static Eigen::Matrix<double, 12, 12> linear_elastic_stiffness(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                                                                const Eigen::Vector3d& x2, const Eigen::Vector3d& x3,
                                                                double lambda, double mu) {
    const Eigen::Matrix<double, 4, 3> g = world_gradients(x0, x1, x2, x3);
    const double volume = std::abs(six_signed_volume(x0, x1, x2, x3)) / 6.0;
    Eigen::Matrix<double, 12, 12> k;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        const Eigen::Vector3d ga = g.row(a).transpose(), gb = g.row(b).transpose();
        k.block<3, 3>(3 * a, 3 * b) = volume * (lambda * ga * gb.transpose() + mu * gb * ga.transpose() +
                                                mu * ga.dot(gb) * Eigen::Matrix3d::Identity());
      }
    return k;
  }

  /// Barycentric coordinates (l0..l3) of p; they sum to one. Returns NaN for a flat tet.
  static Eigen::Vector4d barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                                     const Eigen::Vector3d& x2, const Eigen::Vector3d& x3) {
    Eigen::Matrix3d d;
    d << x1 - x0, x2 - x0, x3 - x0;
    const Eigen::Vector3d xi = d.inverse() * (p - x0);
    return shape_functions(xi);
  }
};

}  // namespace warpslice
