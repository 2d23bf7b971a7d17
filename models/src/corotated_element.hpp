#pragma once
// Private: one element of the corotational model, any element type. The element's small-strain
// stiffness K acts on y = R^T x - X in a frame turned by one rotation per element, R, the polar
// rotation of the deformation gradient at the element's centroid; energy 1/2 y^T K y.
//
// For a linear tet the gradient is constant and the polar rotation makes the energy stationary
// in R (the stress is a function of the symmetric R^T F), so the force is R K y. For 10-node tets
// and hexahedra the strain varies over the element and it is not: the energy's derivative in R,
// the torque g = sum_a f_a x z_a (body frame), adds R (omega x g_a) to node a's force, with
// omega = (tr(S) I - S)^-1 g from the derivative of the polar decomposition and g_a the node's
// shape-function gradient at the centroid. Without that term the forces would not be the
// gradient of any energy, and the solver's line search on the energy would stall. The tangent is
// the exact derivative of these forces (the term included), written out below.
//
// Why not the rotation that makes the energy stationary, which would need no extra term? Under
// tension it runs away from the polar rotation (the linear strain is not objective: a finite
// rotation fakes compression) and is undetermined about the axis of a uniaxial stress.
#include <cmath>
#include <type_traits>

#include <Eigen/Dense>

#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/models/polar_rotation.hpp"

namespace warpslice::models_detail {

template <class Element>
class CorotatedElement {
 public:
  static constexpr int kNodes = Element::kNumNodes;
  static constexpr int kDofs = 3 * kNodes;
  using Matrix = ElementStiffness<Element>;
  using Vector = Eigen::Matrix<double, kDofs, 1>;
  /// Node positions as columns; its column-major storage is the node-major DOF vector.
  using Nodes = Eigen::Matrix<double, 3, kNodes>;

  struct Evaluation {
    Eigen::Matrix3d rotation;
    double energy = 0.0;
    Vector force;  ///< the gradient of the energy in the node positions
  };

  CorotatedElement(const Nodes& rest, const Matrix& stiffness) : m_rest(rest), m_stiffness(stiffness) {
    ElementNodes<Element> nodes;
    for (int k = 0; k < kNodes; ++k) nodes[k] = rest.col(k);
    m_gradients =
        Element::shape_gradients(Element::centroid()) * map_jacobian<Element>(nodes, Element::centroid()).inverse();
  }

  const Matrix& stiffness() const { return m_stiffness; }

  Evaluation evaluate(const Nodes& x) const {
    const State s(*this, x);
    Evaluation out;
    out.rotation = s.r;
    out.energy = 0.5 * flat(s.y).dot(flat(s.f));
    Eigen::Map<Nodes>(out.force.data()) = s.r * s.h;
    return out;
  }

  /// The forces' exact derivative at x (symmetric: they are an energy's gradient); with
  /// `positive`, or where the polar rotation's derivative is undefined (flat elements),
  /// R K R^T alone, positive semi-definite by construction.
  Matrix tangent(const Nodes& x, bool positive) const {
    const State s(*this, x);
    Matrix rotated;
    for (int a = 0; a < kNodes; ++a)
      for (int b = 0; b < kNodes; ++b)
        rotated.template block<3, 3>(3 * a, 3 * b) =
            s.r * m_stiffness.template block<3, 3>(3 * a, 3 * b) * s.r.transpose();
    if (positive || !s.g_invertible) return rotated;
    // In the body frame, for node displacements xi = R^T dx: the rotation turns by w = W xi,
    // dR = R [w]; dz_b = z_b x w + xi_b, df = K dz, and the force's change is R (dh_a - h_a x w).
    Eigen::Matrix<double, 3, kDofs> w_map;
    for (int b = 0; b < kNodes; ++b)
      w_map.template middleCols<3>(3 * b) = s.g_inverse * cross(m_gradients.row(b).transpose());
    Eigen::Matrix<double, kDofs, 3> z_cross;
    for (int b = 0; b < kNodes; ++b) z_cross.template middleRows<3>(3 * b) = cross(s.z.col(b));
    const Matrix dz = Matrix::Identity() + z_cross * w_map;
    const Matrix df = m_stiffness + (m_stiffness * z_cross) * w_map;
    Matrix body;
    for (int j = 0; j < kDofs; ++j) {
      const Eigen::Vector3d w = w_map.col(j);
      const Nodes dz_j = Eigen::Map<const Nodes>(dz.col(j).data());
      const Nodes df_j = Eigen::Map<const Nodes>(df.col(j).data());
      Eigen::Matrix<double, 3, kNodes> dh = df_j;
      if constexpr (!kPolarIsStationary) {
        // d omega = G^-1 (d torque - dG omega), dG = tr(dS) I - dS, dS = R^T dF - [w] S.
        Eigen::Vector3d d_torque = Eigen::Vector3d::Zero();
        for (int a = 0; a < kNodes; ++a) d_torque += df_j.col(a).cross(s.y.col(a)) + s.f.col(a).cross(dz_j.col(a));
        Eigen::Matrix3d ds = -cross(w) * s.stretch + Eigen::Vector3d::Unit(j % 3) * m_gradients.row(j / 3);
        ds = 0.5 * (ds + ds.transpose());
        const Eigen::Vector3d d_sensitivity_omega = ds.trace() * s.omega - ds * s.omega;
        const Eigen::Vector3d d_omega = s.g_inverse * (d_torque - d_sensitivity_omega);
        for (int a = 0; a < kNodes; ++a) dh.col(a) += d_omega.cross(m_gradients.row(a).transpose());
      }
      for (int a = 0; a < kNodes; ++a) dh.col(a) -= s.h.col(a).cross(w);
      body.col(j) = flat(dh);
    }
    Matrix exact;
    for (int a = 0; a < kNodes; ++a)
      for (int b = 0; b < kNodes; ++b)
        exact.template block<3, 3>(3 * a, 3 * b) = s.r * body.template block<3, 3>(3 * a, 3 * b) * s.r.transpose();
    return Matrix(0.5 * (exact + exact.transpose()));
  }

 private:
  static constexpr bool kPolarIsStationary = std::is_same_v<Element, Tet4>;

  // Everything the energy, forces and tangent share at one deformed state (body frame).
  struct State {
    Eigen::Matrix3d r, stretch, g_inverse;  // R, S = R^T F, G^-1 with G = tr(S) I - S
    Nodes z, y, f, h;                       // R^T x, z - X, K y, f + omega x g_a
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();
    bool g_invertible = false;

    State(const CorotatedElement& element, const Nodes& x) {
      const Eigen::Matrix3d deformation = x * element.m_gradients;
      r = polar_rotation(deformation);
      stretch = r.transpose() * deformation;
      stretch = 0.5 * (stretch + stretch.transpose());
      const Eigen::Matrix3d g = stretch.trace() * Eigen::Matrix3d::Identity() - stretch;
      g_invertible = std::abs(g.determinant()) > 1e-10 * std::pow(g.norm(), 3);
      if (g_invertible) g_inverse = g.inverse();
      z = r.transpose() * x;
      y = z - element.m_rest;
      Eigen::Map<Vector>(f.data()) = element.m_stiffness * flat(y);
      h = f;
      if constexpr (!kPolarIsStationary) {
        if (!g_invertible) return;
        // sum_a f_a x X_a vanishes (K y is orthogonal to the rigid rotations), so the torque is
        // taken over y, not z: no cancellation at small strain.
        Eigen::Vector3d torque = Eigen::Vector3d::Zero();
        for (int a = 0; a < kNodes; ++a) torque += f.col(a).cross(y.col(a));
        omega = g_inverse * torque;
        for (int a = 0; a < kNodes; ++a) h.col(a) += omega.cross(element.m_gradients.row(a).transpose());
      }
    }
  };

  static Eigen::Map<const Vector> flat(const Nodes& n) { return Eigen::Map<const Vector>(n.data()); }

  static Eigen::Matrix3d cross(const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
  }

  Nodes m_rest;
  Matrix m_stiffness;
  Eigen::Matrix<double, kNodes, 3> m_gradients;  // rest world gradients of the shape functions at the centroid
};

}  // namespace warpslice::models_detail
