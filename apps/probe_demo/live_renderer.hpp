#pragma once
// One live frame, the same in the window (on its worker thread) and headless: the scene's model
// deformed by the probe at a pose, the chosen modality imaged through that deformation, the
// overlays on top. Settings that rebuild something (probe, beam, model) carry version numbers so
// that a frame rebuilds only what changed.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "image_overlays.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/modalities/window_level.hpp"
#include "warpslice/scene/scene_player.hpp"

namespace warpslice::probe_demo {

enum class Modality {
  Ultrasound,   ///< B-mode from the scene's source (echo volume, or CT / labels with speckle)
  VolumeSlice,  ///< the source volume itself through the deformation: CT or MR with a window, labels, echo
};

struct LiveSettings {
  Probe probe;
  UltrasoundSettings ultrasound;  ///< its display chain applies to Ultrasound frames
  std::string model = "none";
  Modality modality = Modality::Ultrasound;
  WindowLevel window;  ///< VolumeSlice frames
  Overlays overlays;
  /// Bumped by whoever edits: a new probe_version rebuilds the simulator (probe, beam,
  /// frequency), a new display_version only its display chain.
  std::uint64_t probe_version = 0, display_version = 0;
};

/// What the command line can set before the first frame (the window's controls set the same).
struct ViewOptions {
  std::optional<std::string> probe_preset;  ///< probe_preset_names()
  std::optional<Modality> modality;
  std::optional<std::string> window_preset;  ///< ct_window_preset_names(), for a CT slice
  std::optional<Overlays> overlays;
};
/// Applies `options` to `settings` (InputError for an unknown preset), bumping the versions.
void apply_view_options(const ViewOptions& options, LiveSettings& settings);

struct LiveFrame {
  std::uint64_t sequence = 0;  ///< the request's number
  double time_s = 0;
  ProbePose pose;
  int width = 0, height = 0;
  std::vector<std::uint8_t> grey;  ///< the modality's image (for Ultrasound: what `warpslice run` writes)
  std::vector<std::uint8_t> rgba;  ///< grey with the overlays
  ImagePlane plane;
  std::vector<Vec3> deformed;  ///< node positions
  Modality modality = Modality::Ultrasound;
  std::string model;
  std::size_t contact_nodes = 0;
  SliceStats stats;
  double deform_seconds = 0, slice_seconds = 0, acoustic_seconds = 0, display_seconds = 0;
  std::string warning;  ///< a setting that could not be applied (the frame uses the last good one)
};

class LiveRenderer {
 public:
  /// Builds the scene's player (meshing, speckle synthesis, the model's precomputation: seconds),
  /// with the scene's reach set to the mesh: a live probe may go anywhere on the body.
  LiveRenderer(const Scene& scene, std::function<void(const std::string&, double)> progress = {},
               std::function<void(const std::string&)> notice = {});
  ~LiveRenderer();

  /// The settings the scene starts with.
  LiveSettings initial_settings() const;
  /// The probe's first pose (the scene trajectory's start).
  ProbePose start_pose() const;
  const ScenePlayer& player() const { return *m_player; }
  /// What a VolumeSlice frame shows, for the interface ("CT", "MR", "labels", "echo volume").
  std::string volume_name() const;

  /// Deforms and images one frame. A setting that cannot be applied (a model without materials,
  /// a probe the simulator refuses) is reported in LiveFrame::warning and the frame made with the
  /// last good one; it is not tried again until it changes. A model that does not converge, and an
  /// ultrasound frame of an MR scene, throw InputError.
  LiveFrame render(const ProbePose& pose, const LiveSettings& settings, std::uint64_t sequence = 0, double time_s = 0);

 private:
  std::string apply(const LiveSettings& settings);

  std::unique_ptr<ScenePlayer> m_player;
  std::unique_ptr<Slicer> m_slicer;  // VolumeSlice frames, made at the first
  SliceImage m_slice;
  std::uint64_t m_probe_version = 0, m_display_version = 0;  // the scene's own settings are version 0
  std::string m_model, m_tried_model;
};

}  // namespace warpslice::probe_demo
