#include "scripted_path.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice::probe_demo {

ProbeInput scripted_input(int k, int frames) {
  ProbeInput in;
  const double phase = frames > 0 ? double(k) / double(frames) : 0.0;
  if (phase < 0.25) {
    in.press = 1;
  } else if (phase < 0.5) {
    in.slide_lateral = 1;
  } else if (phase < 0.75) {
    in.rotate = 0.6;
    in.tilt = 0.3;
  } else {
    in.slide_across = -1;
    in.press = -0.5;
  }
  return in;
}

ProbeTrajectory replayed_path(const std::vector<TimedPose>& path) {
  return parse_tracked_poses_csv(tracked_poses_csv(ProbeTrajectory(path, "scripted path")), "scripted path");
}

std::vector<TimedPose> scripted_path(ProbeController& controller, int frames, double fps) {
  if (frames < 1 || !(fps > 0) || !std::isfinite(fps))
    throw InputError(
        fmt::format("scripted probe path: need at least one frame and a positive frame rate, got {} "
                    "frames at {} fps",
                    frames, fps));
  std::vector<TimedPose> path;
  path.reserve(static_cast<std::size_t>(frames));
  for (int k = 0; k < frames; ++k) {
    if (k > 0) controller.apply(scripted_input(k, frames), 1.0 / fps);
    // As a trajectory's frame_times computes them: start + k / fps with start 0.
    path.push_back({static_cast<double>(k) / fps, controller.pose()});
  }
  return path;
}

}  // namespace warpslice::probe_demo
