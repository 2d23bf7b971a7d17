#include <algorithm>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "terminal.hpp"
#include "warpslice/scene/scene_recorder.hpp"

namespace warpslice::cli {

int run_scene(const RunArgs& args) {
  Scene scene = read_scene_file(args.scene);
  if (args.out) scene.output_folder = *args.out;
  if (args.threads) scene.ultrasound.threads = *args.threads;
  if (args.trajectory) scene.trajectory = read_tracked_poses_csv(*args.trajectory);
  if (args.fps) scene.fps = *args.fps;
  if (args.reach) scene.reach = *args.reach == "mesh" ? ProbeReach::Mesh : ProbeReach::Trajectory;
  if (args.model) scene.model = *args.model;
  std::unique_ptr<Progress> step;
  std::string step_label;
  const SceneRecording r = record_scene(
      scene, static_cast<std::size_t>(std::max(args.frames, 0)),
      [&](const std::string& label, double fraction) {
        if (label != step_label) {
          step.reset();  // the last step's line is finished before the next one starts
          step = std::make_unique<Progress>("run: " + label), step_label = label;
        }
        step->update(fraction);
      },
      [](const std::string& line) { notice("run: " + line); });
  step.reset();
  const double n = double(r.frames);
  const double total = r.deform_seconds + r.slice_seconds + r.acoustic_seconds + r.display_seconds;
  fmt::print(
      "run: {} frames in {} ({:.1f} frames per second: per frame {:.2f} ms deformation ({}, up to {} contact "
      "nodes), {:.2f} ms slicing, {:.2f} ms acoustics, {:.2f} ms display)\n",
      r.frames, scene.output_folder.string(), n / total, 1e3 * r.deform_seconds / n, scene.model, r.most_contact_nodes,
      1e3 * r.slice_seconds / n, 1e3 * r.acoustic_seconds / n, 1e3 * r.display_seconds / n);
  return 0;
}

}  // namespace warpslice::cli
