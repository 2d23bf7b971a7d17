#include "path_recorder.hpp"

#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice::probe_demo {

bool PathRecorder::add(double time_s, const ProbePose& pose) {
  if (!std::isfinite(time_s)) return false;
  if (!m_poses.empty() && !(time_s > m_poses.back().time_s && time_s - m_poses.back().time_s >= m_min_interval))
    return false;
  pose.validate("recorded probe pose");
  m_poses.push_back({time_s, pose});
  return true;
}

void PathRecorder::write_csv(const std::filesystem::path& path) const {
  if (m_poses.empty()) throw InputError(fmt::format("{}: nothing was recorded", path.string()));
  write_tracked_poses_csv(path, ProbeTrajectory(m_poses, path.string()));
}

}  // namespace warpslice::probe_demo
