#pragma once
// Records the probe's path as a tracker would (time, pose), for replay through `warpslice run`
// with the scene's "trajectory": {"csv": ...} or `warpslice run --trajectory`.
#include <filesystem>
#include <vector>

#include "warpslice/modalities/probe_trajectory.hpp"

namespace warpslice::probe_demo {

class PathRecorder {
 public:
  /// Keeps at most one pose per `min_interval_s` (a tracker's rate; 0 keeps every one).
  explicit PathRecorder(double min_interval_s = 0.0) : m_min_interval(min_interval_s) {}

  /// A pose at `time_s` after the recording's start. Times must increase: an earlier or equal
  /// time, or one closer than the interval to the last kept, is skipped (false).
  bool add(double time_s, const ProbePose& pose);
  bool empty() const { return m_poses.empty(); }
  std::size_t size() const { return m_poses.size(); }
  void clear() { m_poses.clear(); }
  const std::vector<TimedPose>& poses() const { return m_poses; }
  /// Writes the CSV atomically (InputError for an empty recording or an unwritable file).
  void write_csv(const std::filesystem::path& path) const;

 private:
  double m_min_interval;
  std::vector<TimedPose> m_poses;
};

}  // namespace warpslice::probe_demo
