#pragma once
// warpslice-probe --headless: the probe driven along the scripted path (or a tracker CSV) with
// no window, every frame written as `warpslice run` writes it, and the path kept as a CSV that
// `warpslice run --trajectory` replays to the same frames, bit for bit.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "live_renderer.hpp"
#include "stage_timings.hpp"
#include "warpslice/scene/scene.hpp"

namespace warpslice::probe_demo {

struct HeadlessOptions {
  int frames = 60;  ///< the scripted path's; with a trajectory at most this many (0: all)
  double fps = 30.0;
  std::optional<std::filesystem::path> trajectory;  ///< a tracker CSV instead of the scripted path
  std::filesystem::path out = "probe_frames";
  std::optional<std::string> model;  ///< instead of the scene's
  ViewOptions view;
};

struct HeadlessSummary {
  std::size_t frames = 0;
  StageMedians medians;            ///< over the frames
  std::filesystem::path path_csv;  ///< the path driven, as a tracker CSV
};

/// Plays `scene` (its reach set to the mesh by LiveRenderer, as in the window) and writes frame_0000.png, ... ,
/// probe_path.csv and timings.json into options.out (created). `notice` gets one-line messages.
HeadlessSummary run_headless(Scene scene, const HeadlessOptions& options,
                             const std::function<void(const std::string&)>& notice = {});

/// The probe app's scene when none is given: the demo phantom under the paper's linear probe,
/// corotational FEM (the target model), the full B-mode chain.
Scene default_probe_scene();
/// Its JSON text, written next to recorded paths so that `warpslice run` can replay them.
const char* default_probe_scene_json();

}  // namespace warpslice::probe_demo
