#pragma once
// An ultrasound probe pressed into the tissue surface, as displacement constraints on the
// boundary nodes its face touches (the paper's contact model: sticking, no slip).
#include <cstdint>
#include <vector>

#include "warpslice/core/mesh.hpp"
#include "warpslice/core/probe_pose.hpp"
#include "warpslice/models/boundary_conditions.hpp"

namespace warpslice {

/// The probe's face as a contact: its pose (centre where the face first touches the undeformed
/// surface, `axis` the direction it pushes along, `lateral` its long side: the transducer array)
/// and how far it is pressed in. The imaging probe of modalities/ builds one from its own pose.
struct ProbeFace : ProbePose {
  double half_length = 19.0;  ///< along `lateral` (mm)
  double half_width = 5.0;    ///< across it (mm)
  /// 0 for a flat (linear) probe; otherwise the radius of a convex face curved along `lateral`,
  /// as on curvilinear and sector probes (mm).
  double radius = 0.0;
  double depth = 0.0;  ///< indentation along `axis` (mm)

  /// Throws InputError unless axes are non-zero and not parallel, sizes positive, radius zero or
  /// at least the half length, all finite. (Setup files may give axes of any length: they are
  /// normalized here, unlike an imaging probe's pose.)
  void validate(const std::string& source) const;
  /// Where the face is once pressed `depth` along its axis, with axis and lateral orthonormalized.
  ProbePose pressed_pose() const;
};

/// Boundary nodes in front of the face at its depth, each moved along the axis onto the face.
std::vector<PrescribedDisplacement> probe_contact(const Mesh& mesh, const ProbeFace& probe);

/// Boundary nodes the face can touch for any depth up to `max_depth`.
std::vector<std::int32_t> probe_candidates(const Mesh& mesh, const ProbeFace& probe, double max_depth);

}  // namespace warpslice
