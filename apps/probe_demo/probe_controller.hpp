#pragma once
// The hand on the probe: keys and mouse drags mapped onto probe motion, with the face kept on the
// tissue's surface as it slides (contact-following), so that a sonographer's moves (slide, press,
// rotate about the beam, tilt, rock) act as they would on a body.
#include <optional>

#include "surface_follower.hpp"
#include "warpslice/core/probe_pose.hpp"

namespace warpslice::probe_demo {

/// One frame's held controls, each in [-1, 1] (a key held is 1; a joystick could give less).
struct ProbeInput {
  double slide_lateral = 0;  ///< along the array: the image's columns
  double slide_across = 0;   ///< across it: the image plane's normal
  double press = 0;          ///< into the tissue (positive) or lifting off
  double rotate = 0;         ///< about the beam, right-handed: clockwise seen from behind the probe
  double tilt = 0;           ///< about the array: the image plane fans across the body
  double rock = 0;           ///< about the plane's normal: the beam swings within the image
  bool fine = false;         ///< slower, for the last millimetre
};

/// Speeds at full input; `fine` multiplies them.
struct MotionRates {
  double slide_mm_per_s = 15.0;
  double press_mm_per_s = 5.0;
  double turn_rad_per_s = 0.5;
  double fine = 0.2;
};

class ProbeController {
 public:
  /// Starts at `start`; `surface` (may be null: a free probe) is the body it slides on, whose
  /// indentation at the start is kept until pressed or lifted.
  ProbeController(const ProbePose& start, const SurfaceFollower* surface, MotionRates rates = {});

  /// The pose, orthonormal to rounding.
  const ProbePose& pose() const { return m_pose; }
  /// How far the face lies past the rest surface along the beam (mm; negative: lifted off).
  double indentation_mm() const { return m_indentation; }
  /// Whether the line along the beam through the face centre meets the body.
  bool over_surface() const { return m_over_surface; }

  /// Applies `input` held for `dt_s` seconds; true when the pose changed.
  bool apply(const ProbeInput& input, double dt_s);
  /// A mouse drag on the image: the tissue follows the pointer, so dragging right by d mm slides
  /// the probe left by d along the array, and dragging up presses in by the drag.
  bool drag_image(double right_mm, double up_mm);
  /// Back to the start pose and indentation.
  void reset();

  /// The indentation is kept in [-kMaxLift, kMaxPress] mm.
  static constexpr double kMaxLift = 30.0, kMaxPress = 40.0;

 private:
  bool settle(ProbePose moved, double indentation);

  const SurfaceFollower* m_surface;
  MotionRates m_rates;
  double m_reach = 1000.0;  // how far behind the face the surface is looked for (mm)
  ProbePose m_pose, m_start;
  double m_indentation = 0, m_start_indentation = 0;
  bool m_over_surface = false;
};

}  // namespace warpslice::probe_demo
