#pragma once
// Records a scene as `warpslice run` does: plays its frames and writes what its "output" section
// asks for (frame PNGs and EXRs, element ids, a PLUS sequence file, a contact sheet, the
// synthesized speckle) into its output folder. Shared by the CLI and the Python module.
#include <cstddef>
#include <functional>
#include <string>

#include "warpslice/scene/scene.hpp"

namespace warpslice {

/// What a recording took: frames and the summed seconds of each stage.
struct SceneRecording {
  std::size_t frames = 0;
  double deform_seconds = 0, slice_seconds = 0, acoustic_seconds = 0, display_seconds = 0;
  std::size_t most_contact_nodes = 0;
};

/// Plays the first `max_frames` frames of `scene` (0: all) and writes its outputs; each frame's
/// files are there whole or not at all, and the sequence, contact sheet and speckle volume are
/// written atomically at the end. InputError for an MR scene (it makes no ultrasound), IoError
/// for an output folder that cannot be made. `progress(label, fraction)` reports the player's
/// long steps and then the frames; `notice` one-line messages.
SceneRecording record_scene(const Scene& scene, std::size_t max_frames = 0,
                            std::function<void(const std::string&, double)> progress = {},
                            std::function<void(const std::string&)> notice = {});

}  // namespace warpslice
