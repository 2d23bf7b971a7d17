#include "headless_run.hpp"

#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "live_renderer.hpp"
#include "probe_controller.hpp"
#include "scripted_path.hpp"
#include "stage_timings.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/image_file.hpp"

namespace warpslice::probe_demo {
namespace {

const char* const kDefaultScene = R"({"mesh": {"demo_phantom": {}},
  "source": {"demo_phantom": {"spacing_mm": 0.4}}, "model": {"type": "corotational", "tolerance": 1e-5},
  "probe": {"preset": "linear-38", "depth_mm": 70, "spacing_mm": 0.2},
  "trajectory": {"fps": 30, "keys": [{"t": 0, "centre": [30, 45, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
  "reach": "mesh",
  "ultrasound": {"beam": {"focus_depth_mm": 30, "focal_width_mm": 1.5, "samples": 3}},
  "display": {"tgc": [[0, 0], [70, 6]], "dynamic_range_db": 50}}
)";

}  // namespace

const char* default_probe_scene_json() { return kDefaultScene; }

Scene default_probe_scene() { return parse_scene_json(kDefaultScene, "built-in phantom scene"); }

HeadlessSummary run_headless(Scene scene, const HeadlessOptions& options,
                             const std::function<void(const std::string&)>& notice) {
  const auto say = [&](const std::string& line) {
    if (notice) notice(line);
  };
  if (options.frames < (options.trajectory ? 0 : 1))
    throw InputError(fmt::format("--frames must be at least 1, got {}", options.frames));
  if (options.model) scene.model = *options.model;
  // A tracker's CSV is read and checked before anything is loaded or written.
  std::optional<std::string> tracked_text;
  std::optional<ProbeTrajectory> tracked;
  if (options.trajectory) {
    tracked_text = read_file(*options.trajectory);
    tracked = parse_tracked_poses_csv(*tracked_text, options.trajectory->string());
  }
  LiveRenderer renderer(scene, {}, say);
  LiveSettings settings = renderer.initial_settings();
  apply_view_options(options.view, settings);

  std::error_code error;
  std::filesystem::create_directories(options.out, error);
  if (error || !std::filesystem::is_directory(options.out))
    throw IoError(fmt::format("{}: cannot create the output folder: {}", options.out.string(), error.message()));
  HeadlessSummary summary;
  summary.path_csv = options.out / "probe_path.csv";
  // The path as a trajectory read back from the CSV text written, so that the frames are those
  // of its replay.
  const ProbeTrajectory path = [&] {
    if (tracked) {
      write_file_atomically(summary.path_csv, *tracked_text);
      return *tracked;
    }
    const SurfaceFollower surface(renderer.player().mesh());
    ProbeController controller(renderer.start_pose(), &surface);
    const std::vector<TimedPose> scripted = scripted_path(controller, options.frames, options.fps);
    write_tracked_poses_csv(summary.path_csv, ProbeTrajectory(scripted, "scripted path"));
    return replayed_path(scripted);
  }();
  std::vector<double> times = path.frame_times(options.fps);
  if (options.frames > 0 && times.size() > static_cast<std::size_t>(options.frames))
    times.resize(static_cast<std::size_t>(options.frames));

  StageTimings timings;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const LiveFrame f = renderer.render(path.at(times[k]), settings, k, times[k]);
    const std::vector<float> grey(f.grey.begin(), f.grey.end());
    write_image_file(options.out / fmt::format("frame_{:04d}.png", k), f.plane, grey, {0.0f, 255.0f});
    timings.add(f);
  }
  summary.frames = times.size();
  summary.medians = timings.medians();
  const StageMedians& m = summary.medians;
  write_file_atomically(
      options.out / "timings.json",
      fmt::format("{{\"frames\": {}, \"model\": \"{}\", \"median_ms\": {{\"deformation\": {:.4f}, "
                  "\"slicing\": {:.4f}, \"acoustics\": {:.4f}, \"display\": {:.4f}, \"total\": {:.4f}}}, "
                  "\"frames_per_second\": {:.2f}}}\n",
                  summary.frames, scene.model, 1e3 * m.deformation, 1e3 * m.slicing, 1e3 * m.acoustics, 1e3 * m.display,
                  1e3 * m.total, m.total > 0 ? 1.0 / m.total : 0.0));
  return summary;
}

}  // namespace warpslice::probe_demo
