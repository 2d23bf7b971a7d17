#pragma once
// Scene files: one JSON file that says everything a simulated ultrasound sequence needs, so that
// a sequence is reproducible from the file alone and the CLI (`warpslice run`) and the probe demo
// app play the same scenes. Paths are relative to the scene file's folder.
//   {"mesh": "tissue.vtu" | {"demo_phantom": {"max_volume": 1500}},
//    "source": {"echo": "bmode.mha"}                                  (an echo volume: the paper's way)
//            | {"ct": "head.mha", "speckle": "speckle.mha" | {"spacing_mm": 0.4, "seed": 1}}
//            | {"labels": "labels.mha", "speckle": ...}               (ultrasound from anatomy)
//            | {"mr": "t1.nii.gz"}                                    (sliced only: MR makes no ultrasound)
//            | {"demo_phantom": {"spacing_mm": 0.25, "seed": 7}},     (the phantom's speckle envelope;
//                                                                  without a seed, the demo's speckle)
//    "tissues": "tissues.json" | {...},                              (labels and CT; default table)
//    "model": {"type": "none" | "condensed-linear" | "linear" | "corotational" | "mass-spring",
//              "setup": "setup.json" | {...}, "integration": "full" | "b-bar",
//              "tolerance": 1e-9},     (corotational and mass-spring: Newton's force imbalance,
//                                       relative to the load; a live probe needs no more than 1e-6)
//    "probe": {probe JSON, the pose left out: the trajectory gives it},
//    "trajectory": {"keys": [{"t": 0, "centre": [..], "axis": [..], "lateral": [..]}, ...]
//                  | "csv": "tracked.csv", "fps": 10},
//    "reach": "trajectory" | "mesh",   (where the probe may go: along the trajectory only, so the
//                                        condensed model and the synthesized speckle cover what its
//                                        frames touch and image; or anywhere on the mesh, as the live
//                                        probe app needs: every free surface node condensed, speckle
//                                        over the whole mesh)
//    "ultrasound": {"frequency_mhz": 3.5, "reflection_gain": 20, "scatter_gain": 1, "pulse_length_mm": 0.6,
//                   "interpolation": "linear", "off_plane_interpolation": "nearest", "scan_lines": 0,
//                   "beam": {"aperture_mm": .., "focus_depth_mm": .., "focal_width_mm": .., "samples": 5},
//                   "threads": 0},
//    "display": {"decompress_db": 50, "tgc": [[depth_mm, dB], ...], "gain_db": -30,
//                "dynamic_range_db": 60, "grey_map": [[level, grey], ...], "background": 0},
//               (gain_db defaults to -dynamic_range_db / 2, which shows soft tissue's median
//                speckle envelope, 1 in a synthetic envelope volume, at mid grey; to 0 with
//                decompress_db, which gives an 8-bit volume's greys back)
//    "output": {"folder": "frames", "png": true, "mha": "sequence.mha", "exr": false,
//               "element_ids": false, "contact_sheet": "contact_sheet.png",
//               "speckle_volume": "speckle.mha"}}      (the synthesized speckle envelope, float32,
//                                                       to give as source.speckle next time)
// Every key is checked: an unknown or mistyped one is an error naming it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "warpslice/core/sampling.hpp"
#include "warpslice/core/volume.hpp"
#include "warpslice/elements/element_stiffness.hpp"
#include "warpslice/modalities/probe.hpp"
#include "warpslice/modalities/probe_trajectory.hpp"
#include "warpslice/modalities/tissue_table.hpp"
#include "warpslice/modalities/ultrasound_simulator.hpp"
#include "warpslice/modalities/window_level.hpp"
#include "warpslice/models/newton_options.hpp"

namespace warpslice {

enum class SceneSource { Echo, Ct, Labels, Mr, DemoPhantom };
enum class ProbeReach { Trajectory, Mesh };

/// What each kind of source is, one row per SceneSource: every place that decides whether a
/// source makes ultrasound, how a slice of it interpolates or how a viewer names and windows it
/// reads its row here.
struct SceneSourceKind {
  SceneSource source;
  const char* key;                    ///< its key in a scene's "source"
  const char* volume_name;            ///< what a viewer calls its volume
  bool makes_ultrasound;              ///< false for MR: sliced only
  bool hounsfield;                    ///< voxels in HU: CT's window presets apply
  Interpolation slice_interpolation;  ///< labels are categories: nearest, never a blend of two
};
inline constexpr std::array<SceneSourceKind, 5> kSceneSourceKinds{{
    {SceneSource::Echo, "echo", "echo volume", true, false, Interpolation::Linear},
    {SceneSource::Ct, "ct", "CT", true, true, Interpolation::Linear},
    {SceneSource::Labels, "labels", "labels", true, false, Interpolation::Nearest},
    {SceneSource::Mr, "mr", "MR", false, false, Interpolation::Linear},
    {SceneSource::DemoPhantom, "demo_phantom", "echo volume", true, false, Interpolation::Linear},
}};
constexpr const SceneSourceKind& source_kind(SceneSource source) {
  return kSceneSourceKinds[static_cast<std::size_t>(source)];
}
/// The window a slice of an HU volume opens with.
inline constexpr const char* kDefaultCtWindowPreset = "ct-soft-tissue";
/// The window a slice of the source's volume opens with: kDefaultCtWindowPreset for HU, else the
/// volume's 1-99 % percentiles.
WindowLevel default_window(SceneSource source, const Volume& volume);

struct Scene {
  std::filesystem::path file;  ///< the scene file (for messages and relative paths)

  std::optional<std::filesystem::path> mesh;  ///< empty: the demo phantom
  double phantom_max_volume = 1500.0;

  SceneSource source = SceneSource::Echo;
  std::filesystem::path volume;                  ///< echo, CT, label or MR volume
  std::optional<std::filesystem::path> speckle;  ///< empty: synthesized
  double speckle_spacing_mm = 0.4;               ///< synthesized speckle (and the demo phantom's)
  std::uint64_t speckle_seed = 1;
  TissueTable tissues = TissueTable::defaults();

  std::string model = "none";
  std::optional<std::filesystem::path> setup_file;
  std::string setup_text;  ///< the setup JSON (from the file or inline); empty: the model needs none
  VolumetricIntegration integration = VolumetricIntegration::Full;
  NewtonOptions newton;

  Probe probe;
  ProbeTrajectory trajectory{{TimedPose{}}, "scene"};
  double fps = 10.0;
  ProbeReach reach = ProbeReach::Trajectory;

  UltrasoundSettings ultrasound;

  std::filesystem::path output_folder = "frames";
  bool png = true;
  std::optional<std::string> mha;  ///< a multi-frame sequence file in the output folder
  bool exr = false;
  bool element_ids = false;
  std::optional<std::string> contact_sheet;   ///< one PNG of up to 12 frames
  std::optional<std::string> speckle_volume;  ///< where to keep a synthesized speckle envelope (.mha)
};

/// Parses and checks a scene; InputError naming the file and the key (e.g. "scene.json:
/// display: unknown key ...") for anything wrong. The setup, tissue table and trajectory CSV are
/// read here; meshes and volumes later, by the player.
Scene parse_scene_json(const std::string& text, const std::filesystem::path& file);
Scene read_scene_file(const std::filesystem::path& path);

/// A scene's "ultrasound" and "display" sections, {"ultrasound": {...}, "display": {...}} (either
/// may be left out), for `probe`, with the defaults a scene gives them (the probe's elevation as
/// the beam's aperture, 7.5 MHz for a linear probe and 3.5 MHz otherwise): what a simulator built
/// outside a scene (from Python) takes to render the scene's frames. Errors name `source`.
UltrasoundSettings parse_ultrasound_settings_json(const std::string& text, const Probe& probe,
                                                  const std::string& source);

}  // namespace warpslice
