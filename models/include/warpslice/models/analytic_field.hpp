#pragma once
// Deformations given in closed form: exact references for tests, and the demo's indentation.
#include "warpslice/models/deformation_source.hpp"

namespace warpslice {

/// x = linear * X + translation. Its inverse is known exactly, so slices of it can be checked
/// against a direct resample of the reference volume.
class AffineField final : public DeformationSource {
 public:
  AffineField(const Mat3& linear, const Vec3& translation);
  std::string name() const override { return "affine"; }
  void displacements(const Mesh& mesh, std::span<Vec3> u) const override;
  Vec3 deformed(const Vec3& rest) const { return m_linear * rest + m_translation; }
  Vec3 rest(const Vec3& deformed) const { return m_inverse * (deformed - m_translation); }

 private:
  Mat3 m_linear;
  Mat3 m_inverse;
  Vec3 m_translation;
};

/// A smooth, non-inverting stand-in for a probe pressing into the top (z = top_z) of a block whose
/// bottom (z = bottom_z) is fixed: the surface under the probe moves `depth` mm along the probe
/// axis, decaying away from the probe face and towards the bottom. Replaced by FEM in the models
/// that follow; kept for exact, solver-free scenes.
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

class IndentationField final : public DeformationSource {
 public:
  explicit IndentationField(const IndentationParameters& parameters);
  std::string name() const override { return "analytic-indentation"; }
  void displacements(const Mesh& mesh, std::span<Vec3> u) const override;
  Vec3 displacement(const Vec3& rest) const;

 private:
  IndentationParameters m_p;
};

}  // namespace warpslice
