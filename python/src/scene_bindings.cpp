// Scenes (the scene files of `warpslice run`): a player that loads a scene's mesh, volumes and
// model once and renders any frame of its trajectory as numpy arrays, the GIL released while it
// prepares and renders. The batch sweeps (warpslice.batch) run on it.
#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <mutex>

#include "bindings.hpp"
#include "scene.hpp"
#include "scene_player.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice::python {
namespace {

template <class T>
py::array copy_image(const std::vector<T>& values, const ImagePlane& plane) {
  py::array_t<T> out({static_cast<py::ssize_t>(plane.size[1]), static_cast<py::ssize_t>(plane.size[0])});
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

py::dict pose_dict(const ProbePose& pose) {
  py::dict d;
  d["centre"] = std::vector<double>{pose.centre.x(), pose.centre.y(), pose.centre.z()};
  d["axis"] = std::vector<double>{pose.axis.x(), pose.axis.y(), pose.axis.z()};
  d["lateral"] = std::vector<double>{pose.lateral.x(), pose.lateral.y(), pose.lateral.z()};
  return d;
}

class PyScenePlayer {
 public:
  // A scene file, or the same JSON as a dict whose relative paths start at `folder`.
  PyScenePlayer(const py::object& scene, const std::filesystem::path& folder) {
    Scene parsed;
    if (py::isinstance<py::dict>(scene)) {
      const std::string text = py::module_::import("json").attr("dumps")(scene).cast<std::string>();
      parsed = parse_scene_json(text, folder / "scene.json");
    } else {
      parsed = read_scene_file(scene.cast<std::filesystem::path>());
    }
    py::gil_scoped_release unlocked;
    m_player = std::make_unique<ScenePlayer>(parsed);
  }

  std::size_t num_frames() const { return m_player->num_frames(); }
  double frame_time(std::size_t k) const {
    check_frame(k);
    return m_player->frame_time(k);
  }

  py::dict render(std::size_t k) {
    check_frame(k);
    SceneFrame frame;
    UltrasoundFrame last;
    {
      py::gil_scoped_release unlocked;
      const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
      frame = m_player->render(k);
      last = *frame.image;  // the player's image lives until its next render: copied under the lock
    }
    py::dict d;
    d["index"] = frame.index;
    d["time_s"] = frame.time_s;
    d["pose"] = pose_dict(frame.pose);
    d["grey"] = copy_image(last.grey, last.plane);
    d["envelope"] = copy_image(last.envelope, last.plane);
    d["element_ids"] = copy_image(last.element_ids, last.plane);
    d["contact_nodes"] = frame.contact_nodes;
    d["deform_seconds"] = frame.deform_seconds;
    d["slice_seconds"] = last.slice_seconds;
    d["acoustic_seconds"] = last.acoustic_seconds;
    d["display_seconds"] = last.display_seconds;
    d["converged"] = frame.solve.converged;
    return d;
  }

 private:
  void check_frame(std::size_t k) const {
    if (k >= m_player->num_frames())
      throw InputError(
          fmt::format("scene: frame {} does not exist: the trajectory has {} frames", k, m_player->num_frames()));
  }
  std::unique_ptr<ScenePlayer> m_player;
  std::mutex m_busy;
};

}  // namespace

void bind_scenes(py::module_& m) {
  m.def(
      "scene_frame_times",
      [](const py::object& scene, const std::filesystem::path& folder) {
        const Scene parsed =
            py::isinstance<py::dict>(scene)
                ? parse_scene_json(py::module_::import("json").attr("dumps")(scene).cast<std::string>(),
                                   folder / "scene.json")
                : read_scene_file(scene.cast<std::filesystem::path>());
        return parsed.trajectory.frame_times(parsed.fps);
      },
      py::arg("scene"), py::arg("folder") = ".",
      "The times (s) of a scene's frames, from its trajectory and fps: what ScenePlayer.render takes, without "
      "loading the scene.");
  py::class_<PyScenePlayer>(m, "ScenePlayer",
                            "A scene (as `warpslice run` plays it) loaded once: any frame of its trajectory on demand.")
      .def(py::init<const py::object&, const std::filesystem::path&>(), py::arg("scene"), py::arg("folder") = ".",
           "`scene`: a scene file's path, or the same JSON as a dict whose relative paths start at `folder`. Loads "
           "the mesh and volumes, synthesizes speckle and prepares the model (the GIL released).")
      .def_property_readonly("num_frames", &PyScenePlayer::num_frames)
      .def("frame_time", &PyScenePlayer::frame_time, py::arg("k"), "the trajectory's time of frame k (s)")
      .def("render", &PyScenePlayer::render, py::arg("k"),
           "Deforms and renders frame k: a dict of index, time_s, pose (centre, axis, lateral), grey ((height, width) "
           "uint8, the display), envelope (float32), element_ids (int32), contact_nodes, the seconds of each stage "
           "and whether the model converged.");
}

}  // namespace warpslice::python
