#pragma once
// Where each pixel of a probe's image lies on its beams. A linear array fires parallel scan lines
// along its axis; convex and phased arrays fire rays from an apex behind (convex) or at (phased)
// the face centre. A point of the image plane has a scan-line coordinate (which line, continuous)
// and a depth along that line from the face: the coordinates in which a scanner acquires echoes
// before scan conversion, and in which attenuation and shadows accumulate.
#include <cstdint>
#include <vector>

#include "warpslice/core/types.hpp"
#include "warpslice/modalities/probe.hpp"

namespace warpslice {

class ScanGeometry {
 public:
  /// `lines` scan lines across the field of view (at least 2). 0 picks the default: for a linear
  /// probe one per image column, so that lines run through pixel centres; for convex and phased
  /// probes enough that neighbouring lines are at most one pixel apart at the deepest point.
  /// Throws InputError for an invalid probe or more than 65536 lines.
  explicit ScanGeometry(const Probe& probe, int lines = 0);

  int num_lines() const { return m_lines; }
  ProbeType type() const { return m_type; }
  double max_depth() const { return m_depth; }

  /// The point of the image plane (lateral offset, depth below the face centre along the axis;
  /// the coordinates of Probe::pixel_position) at `depth` mm along line `line`.
  Vec2 point_on_line(double line, double depth) const;
  /// Unit direction of line `line` in the same coordinates.
  Vec2 direction(double line) const;
  /// (line, depth along it) of a point of the image plane: the inverse of point_on_line. Lines
  /// outside [0, lines - 1] and depths outside [0, max_depth] mean the point is outside the field
  /// of view's beams.
  Vec2 beam_coordinates(double lateral, double depth_below_face) const;

 private:
  ProbeType m_type;
  int m_lines = 0;
  double m_depth = 0;
  double m_first = 0, m_pitch = 0;  // line l sits at m_first + l * m_pitch: mm (linear) or radians
  double m_radius = 0;              // convex: the face's radius; the apex is at depth -radius
};

/// Per-pixel beam coordinates of a probe's image (Probe::grid()), row-major like SliceImage:
/// NaN outside the field of view.
struct BeamMaps {
  std::int64_t width = 0, height = 0;
  std::vector<float> scan_line;
  std::vector<float> depth_mm;
};
BeamMaps beam_maps(const Probe& probe, const ScanGeometry& scan);

}  // namespace warpslice
