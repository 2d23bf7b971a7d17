#pragma once
// The probe path the headless mode and the screenshot test drive: what a hand does in a first
// scan, through the same controller as the keys (so contact-following is in it): press in, slide
// along the array, rotate and tilt, slide across while lifting a little. Frame k is at k / fps.
#include <vector>

#include "probe_controller.hpp"
#include "warpslice/modalities/probe_trajectory.hpp"

namespace warpslice::probe_demo {

/// `frames` poses from the controller's current pose (frame 0), at 1 / fps apart: the first
/// quarter presses in, the second slides along the array, the third rotates about the beam and
/// tilts, the last slides across and lifts by half the press. Moves `controller`.
std::vector<TimedPose> scripted_path(ProbeController& controller, int frames, double fps);

/// The path as a tracker CSV replays it (written and read back): what `warpslice run --trajectory`
/// images at each key's time, bit for bit. Frames are drawn from this, not from the poses
/// themselves, whose quaternion round trip may differ in the last bit.
ProbeTrajectory replayed_path(const std::vector<TimedPose>& path);

/// The input the scripted path holds at frame k of `frames`.
ProbeInput scripted_input(int k, int frames);

}  // namespace warpslice::probe_demo
