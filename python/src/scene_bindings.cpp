// Scenes (the scene files of `warpslice run`): a player that loads a scene's mesh, volumes and
// model once and renders any frame of its trajectory as numpy arrays, the GIL released while it
// prepares and renders. The batch sweeps (warpslice.batch) run on it.
#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdio>
#include <functional>
#include <mutex>
#include <optional>

#include "bindings.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/scene/scene.hpp"
#include "warpslice/scene/scene_player.hpp"
#include "warpslice/scene/scene_recorder.hpp"

namespace warpslice::python {
namespace {

// A scene file, or the same JSON as a dict whose relative paths start at `folder`.
Scene scene_of(const py::object& scene, const std::filesystem::path& folder) {
  if (py::isinstance<py::dict>(scene))
    return parse_scene_json(json_text(scene, (folder / "scene.json").string()), folder / "scene.json");
  return read_scene_file(scene.cast<std::filesystem::path>());
}

class PyScenePlayer {
 public:
  // A scene file, or the same JSON as a dict whose relative paths start at `folder`.
  PyScenePlayer(const py::object& scene, const std::filesystem::path& folder) {
    const Scene parsed = scene_of(scene, folder);
    py::gil_scoped_release unlocked;
    m_player = std::make_shared<ScenePlayer>(parsed);
  }

  // What the player loaded, shared with Python: each keeps the player alive. Python's Volume
  // offers no way to write its voxels (its array is a read-only view), so the const it loses
  // here is kept.
  PyMesh mesh() const { return {std::shared_ptr<const Mesh>(m_player, &m_player->mesh()), m_player->grid()}; }
  std::shared_ptr<Volume> volume() const { return shared(m_player->volume()); }
  py::object speckle() const {
    const bool none = std::visit([](const auto& v) { return v.empty(); }, m_player->speckle().voxel_data());
    if (none) return py::none();
    return py::cast(shared(m_player->speckle()));
  }
  Probe probe() const { return m_player->scene().probe; }
  void set_display(const DisplayChain& display) {
    py::gil_scoped_release unlocked;  // the frame being rendered may take a while: others run meanwhile
    const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
    m_player->set_display(display);
  }

  std::size_t num_frames() const { return m_player->num_frames(); }
  double frame_time(std::size_t k) const {
    check_frame(k);
    return m_player->frame_time(k);
  }

  py::dict render(std::size_t k, bool with_deformed_nodes) {
    check_frame(k);
    SceneFrame frame;
    const Probe::Grid grid = m_player->scene().probe.grid();
    FrameArrays images(grid.width, grid.height);
    double slice_seconds = 0, acoustic_seconds = 0, display_seconds = 0;
    std::vector<double> deformed;  // x, y, z per node
    {
      py::gil_scoped_release unlocked;
      const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
      frame = m_player->render(k);
      // The player's image lives until its next render: read out under the lock.
      images.fill(*frame.image);
      slice_seconds = frame.image->slice_seconds;
      acoustic_seconds = frame.image->acoustic_seconds;
      display_seconds = frame.image->display_seconds;
      if (with_deformed_nodes) {
        const std::span<const Vec3> x = m_player->deformed_nodes();
        deformed.assign(x.data()->data(), x.data()->data() + 3 * x.size());
      }
    }
    py::dict d;
    d["index"] = frame.index;
    d["time_s"] = frame.time_s;
    d["pose"] = pose_dict(frame.pose);
    d["grey"] = images.grey;
    d["envelope"] = images.envelope;
    d["element_ids"] = images.element_ids;
    d["contact_nodes"] = frame.contact_nodes;
    d["deform_seconds"] = frame.deform_seconds;
    d["slice_seconds"] = slice_seconds;
    d["acoustic_seconds"] = acoustic_seconds;
    d["display_seconds"] = display_seconds;
    d["converged"] = frame.solve.converged;
    if (with_deformed_nodes) {
      const auto n = static_cast<py::ssize_t>(deformed.size() / 3);
      d["deformed_nodes"] = owned_array(std::move(deformed), {n, 3});
    }
    return d;
  }

 private:
  void check_frame(std::size_t k) const {
    if (k >= m_player->num_frames())
      throw InputError(
          fmt::format("scene: frame {} does not exist: the trajectory has {} frames", k, m_player->num_frames()));
  }
  std::shared_ptr<Volume> shared(const Volume& v) const {
    return std::shared_ptr<Volume>(m_player, const_cast<Volume*>(&v));
  }
  std::shared_ptr<ScenePlayer> m_player;
  std::mutex m_busy;
};

}  // namespace

void bind_scenes(py::module_& m) {
  m.def(
      "scene_frame_times",
      [](const py::object& scene, const std::filesystem::path& folder) {
        const Scene parsed = scene_of(scene, folder);
        return parsed.trajectory.frame_times(parsed.fps);
      },
      py::arg("scene"), py::arg("folder") = ".",
      "The times (s) of a scene's frames, from its trajectory and fps: what ScenePlayer.render takes, without "
      "loading the scene.");
  m.def(
      "run_scene",
      [](const py::object& scene, const std::filesystem::path& folder, const std::optional<std::filesystem::path>& out,
         std::size_t frames, bool progress) {
        Scene parsed = scene_of(scene, folder);
        if (out) parsed.output_folder = *out;
        SceneRecording r;
        {
          py::gil_scoped_release unlocked;
          r = record_scene(parsed, frames, progress ? tenths_on_stderr("run: ") : nullptr,
                           progress ? [](const std::string& line) { std::fprintf(stderr, "run: %s\n", line.c_str()); }
                                    : std::function<void(const std::string&)>());
        }
        py::dict d;
        d["frames"] = r.frames;
        d["output_folder"] = parsed.output_folder;
        d["deform_seconds"] = r.deform_seconds;
        d["slice_seconds"] = r.slice_seconds;
        d["acoustic_seconds"] = r.acoustic_seconds;
        d["display_seconds"] = r.display_seconds;
        d["most_contact_nodes"] = r.most_contact_nodes;
        return d;
      },
      py::arg("scene"), py::arg("folder") = ".", py::arg("out") = py::none(), py::arg("frames") = 0,
      py::arg("progress") = false,
      "Plays a scene and writes its outputs as `warpslice run` does (the same files, bit for bit): `out` replaces "
      "its output folder, `frames` > 0 plays the first ones only. Returns the frame count, the folder and the "
      "summed seconds of each stage. The GIL is released.");
  py::class_<PyScenePlayer>(m, "ScenePlayer",
                            "A scene (as `warpslice run` plays it) loaded once: any frame of its trajectory on demand.")
      .def(py::init<const py::object&, const std::filesystem::path&>(), py::arg("scene"), py::arg("folder") = ".",
           "`scene`: a scene file's path, or the same JSON as a dict whose relative paths start at `folder`. Loads "
           "the mesh and volumes, synthesizes speckle and prepares the model (the GIL released).")
      .def_property_readonly("num_frames", &PyScenePlayer::num_frames)
      .def("frame_time", &PyScenePlayer::frame_time, py::arg("k"), "the trajectory's time of frame k (s)")
      .def("render", &PyScenePlayer::render, py::arg("k"), py::arg("deformed_nodes") = false,
           "Deforms and renders frame k: a dict of index, time_s, pose (centre, axis, lateral), grey ((height, width) "
           "uint8, the display), envelope (float32), element_ids (int32), contact_nodes, the seconds of each stage "
           "and whether the model converged; with `deformed_nodes`, the (n, 3) node positions of the frame too.")
      .def_property_readonly("mesh", &PyScenePlayer::mesh, "the scene's rest mesh (the demo phantom's, or its file's)")
      .def_property_readonly("volume", &PyScenePlayer::volume,
                             "the scene's volume: the echo envelope (the demo phantom's synthesized one), CT, labels "
                             "or MR")
      .def_property_readonly("speckle", &PyScenePlayer::speckle,
                             "the speckle envelope volume of a ct or labels source (read or synthesized), else None")
      .def_property_readonly("probe", &PyScenePlayer::probe,
                             "the scene's probe, at a placeholder pose (the trajectory gives each frame's)")
      .def("set_display", &PyScenePlayer::set_display, py::arg("display"),
           "Another DisplayChain for the frames to come (a live gain, TGC or dynamic-range control).");
}

}  // namespace warpslice::python
