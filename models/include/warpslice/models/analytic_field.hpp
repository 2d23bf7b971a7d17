#pragma once
// Deformations given in closed form: exact references for tests, and a solver-free indentation.
#include <functional>

#include "warpslice/models/deformation_source.hpp"

namespace warpslice {

/// A displacement field u(X) evaluated at every node; takes no boundary conditions.
class AnalyticField : public DeformationSource {
 public:
  AnalyticField(const Mesh& mesh, std::string name, std::function<Vec3(const Vec3&)> displacement);
  AnalyticField(const Mesh&&, std::string, std::function<Vec3(const Vec3&)>) = delete;  // keeps the mesh by reference
  std::string name() const override { return m_name; }
  void set_boundary_conditions(const BoundaryConditions& bc) override;
  SolveReport solve() override;
  Vec3 displacement(const Vec3& rest) const { return m_field(rest); }

 private:
  std::string m_name;
  std::function<Vec3(const Vec3&)> m_field;
};

/// x = linear * X + translation, with its exact inverse.
class AffineMap {
 public:
  AffineMap(const Mat3& linear, const Vec3& translation);
  Vec3 deformed(const Vec3& rest) const { return m_linear * rest + m_translation; }
  Vec3 rest(const Vec3& deformed) const { return m_inverse * (deformed - m_translation); }
  Vec3 displacement(const Vec3& rest) const { return deformed(rest) - rest; }
  const Mat3& linear() const { return m_linear; }

 private:
  Mat3 m_linear, m_inverse;
  Vec3 m_translation;
};

// Each field keeps the mesh by reference: a temporary mesh is refused.
AnalyticField affine_field(const Mesh& mesh, const AffineMap& map);
AnalyticField affine_field(const Mesh&&, const AffineMap&) = delete;
/// Rigid rotation by `angle` (radians) about `axis` through `centre`.
AnalyticField rigid_rotation_field(const Mesh& mesh, const Vec3& axis, double angle, const Vec3& centre);
AnalyticField rigid_rotation_field(const Mesh&&, const Vec3&, double, const Vec3&) = delete;
/// Pure bending of a beam along x about the y axis with curvature `curvature` (1/mm), the
/// neutral axis at z = z0: X = (x, y, z) -> ((R - (z - z0)) sin(x/R), y, ...), R = 1/curvature.
AnalyticField bending_field(const Mesh& mesh, double curvature, double z0);
AnalyticField bending_field(const Mesh&&, double, double) = delete;

/// A smooth, non-inverting stand-in for a probe pressing into the top (z = top_z) of a block whose
/// bottom (z = bottom_z) is fixed: the surface under the probe moves `depth` mm along the probe
/// axis, decaying away from the probe face and towards the bottom.
struct IndentationParameters {
  Vec3 contact_centre{30, 45, 90};  ///< centre of the probe face on the undeformed surface (mm)
  Vec3 axis{0, 0, -1};              ///< unit direction the probe pushes along
  Vec3 lateral{1, 0, 0};            ///< unit direction of the probe's long side
  double depth = 5.0;               ///< indentation (mm)
  double half_length = 20.0;        ///< half length of the probe face along `lateral` (mm)
  double falloff = 12.0;            ///< decay length away from the face (mm)
  double bottom_z = 0.0;
  double top_z = 90.0;
};

/// Throws InputError for an invalid parameter set.
Vec3 indentation_displacement(const IndentationParameters& p, const Vec3& rest);
AnalyticField indentation_field(const Mesh& mesh, const IndentationParameters& parameters);
AnalyticField indentation_field(const Mesh&&, const IndentationParameters&) = delete;

}  // namespace warpslice
