// The modality chain: B-mode ultrasound frames through a deformation (from an echo volume, or
// from CT or a label volume with a speckle volume), the scanner's display chain, CT and MR
// window/level, and synthetic speckle volumes. Settings are dicts of a scene file's sections
// ("ultrasound", "display", "tissues"), parsed by the scene's own reader, so that a frame made
// here with a scene's settings is `warpslice run`'s, bit for bit. The GIL is released while a
// simulator is built and while it renders.
#include <chrono>
#include <mutex>

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/image_file.hpp"
#include "warpslice/modalities/display_chain.hpp"
#include "warpslice/modalities/speckle_volume.hpp"
#include "warpslice/modalities/tissue_table.hpp"
#include "warpslice/modalities/ultrasound_simulator.hpp"
#include "warpslice/modalities/window_level.hpp"
#include "warpslice/scene/scene.hpp"

namespace warpslice::python {
namespace {

UltrasoundSettings settings_of(const py::object& ultrasound, const py::object& display, const Probe& probe,
                               const std::string& source) {
  py::dict sections;
  if (!ultrasound.is_none()) sections["ultrasound"] = ultrasound;
  if (!display.is_none()) sections["display"] = display;
  return parse_ultrasound_settings_json(json_text(sections, source), probe, source);
}

DisplayChain display_of(const py::object& display, const std::string& source) {
  if (py::isinstance<DisplayChain>(display)) return display.cast<DisplayChain>();
  if (!display.is_none() && !py::isinstance<py::dict>(display))
    throw InputError(fmt::format("{}: a display is a DisplayChain or a scene's \"display\" dict", source));
  return settings_of(py::none(), display, Probe{}, source).display;
}

TissueTable tissues_of(const py::object& tissues, const std::string& source) {
  if (tissues.is_none()) return TissueTable::defaults();
  if (py::isinstance<py::dict>(tissues))
    return parse_tissue_table_json(json_text(tissues, source + ": tissues"), source + ": tissues");
  std::filesystem::path path;
  try {
    path = tissues.cast<std::filesystem::path>();
  } catch (const py::cast_error&) {
    throw InputError(source + ": tissues must be a tissue table dict or the path of its JSON file");
  }
  return read_tissue_table(path);
}

std::shared_ptr<Volume> volume_of(const py::object& volume, const char* what, const std::string& source) {
  if (!py::isinstance<Volume>(volume))
    throw InputError(fmt::format("{}: {} must be a Volume (warpslice.read_volume or warpslice.Volume)", source, what));
  return volume.cast<std::shared_ptr<Volume>>();
}

// A pose as a dict of centre, axis and lateral, or a Probe's.
ProbePose pose_of(const py::object& pose, const std::string& what) {
  return py::isinstance<Probe>(pose) ? pose.cast<const Probe&>().pose : pose_from_dict(pose, what);
}

py::dict step_dict(const DisplayStep& step) {
  py::dict d;
  d["step"] = display_step_name(step);
  const auto pairs = [](const std::vector<Vec2>& points) {
    py::list out;
    for (const Vec2& p : points) out.append(py::make_tuple(p.x(), p.y()));
    return out;
  };
  std::visit(
      [&](const auto& s) {
        using S = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<S, LogDecompression> || std::is_same_v<S, LogCompression>)
          d["dynamic_range_db"] = s.dynamic_range_db;
        else if constexpr (std::is_same_v<S, OverallGain>)
          d["gain_db"] = s.gain_db;
        else if constexpr (std::is_same_v<S, TimeGainCompensation>)
          d["depth_gain_db"] = pairs(s.depth_gain_db);
        else
          d["level_grey"] = pairs(s.level_grey);
      },
      step);
  return d;
}

using FloatImage2 = py::array_t<float, py::array::c_style | py::array::forcecast>;

FloatImage2 float_image(const py::handle& array, const char* what) {
  auto a = FloatImage2::ensure(array);
  if (!a || a.ndim() != 2) throw InputError(fmt::format("{}: expected a (height, width) array", what));
  return a;
}

py::array apply_display(const DisplayChain& chain, const py::handle& values, const py::handle& depth_mm,
                        const py::object& field_of_view, int threads) {
  const FloatImage2 v = float_image(values, "DisplayChain.apply: values");
  const FloatImage2 depth = float_image(depth_mm, "DisplayChain.apply: depth_mm");
  if (depth.shape(0) != v.shape(0) || depth.shape(1) != v.shape(1))
    throw InputError("DisplayChain.apply: depth_mm must have the shape of values");
  const std::int64_t h = v.shape(0), w = v.shape(1);
  const PixelMask fov = field_of_view.is_none()
                            ? PixelMask::full(w, h)
                            : mask_from_array(field_of_view, w, h, "DisplayChain.apply: field_of_view");
  py::array_t<std::uint8_t> out({h, w});
  const auto n = static_cast<std::size_t>(w * h);
  {
    py::gil_scoped_release unlocked;
    chain.apply({v.data(), n}, {depth.data(), n}, fov, {out.mutable_data(), n}, threads);
  }
  return out;
}

// A frame as Python gets it: arrays of its own (the simulator's frame is reused by its next render).
struct PyUltrasoundFrame {
  py::object grey, envelope, element_ids;
  py::dict stats;
  ImagePlane plane;
  double slice_seconds = 0, acoustic_seconds = 0, display_seconds = 0;
};

// The simulator with what it keeps references to: the mesh and volumes live as long as it does.
class PyUltrasoundSimulator {
 public:
  PyUltrasoundSimulator(const PyMesh& mesh, const Probe& probe, const py::object& echo, const py::object& ct,
                        const py::object& labels, const py::object& speckle, const py::object& tissues,
                        const py::object& ultrasound, const py::object& display)
      : m_mesh(mesh.mesh), m_probe(probe) {
    const std::string source = "UltrasoundSimulator";
    const int sources = int(!echo.is_none()) + int(!ct.is_none()) + int(!labels.is_none());
    if (sources != 1) throw InputError(source + ": give exactly one of echo, ct and labels");
    if (!echo.is_none() && !speckle.is_none())
      throw InputError(source + ": speckle applies to ct and labels sources only (an echo volume has its own)");
    if (!echo.is_none() && !tissues.is_none()) throw InputError(source + ": tissues applies to ct and labels only");
    if (echo.is_none() && speckle.is_none())
      throw InputError(source + ": a ct or labels source needs a speckle envelope volume (make_speckle_envelope)");
    const bool chain = py::isinstance<DisplayChain>(display);
    UltrasoundSettings settings = settings_of(ultrasound, chain ? py::none() : display, probe, source);
    if (chain) settings.display = display.cast<DisplayChain>();
    if (!echo.is_none()) {
      m_volumes = {volume_of(echo, "echo", source)};
      py::gil_scoped_release unlocked;
      m_simulator = std::make_unique<UltrasoundSimulator>(*m_mesh, *m_volumes[0], probe, settings);
    } else {
      m_volumes = {volume_of(ct.is_none() ? labels : ct, ct.is_none() ? "labels" : "ct", source),
                   volume_of(speckle, "speckle", source)};
      TissueTable table = tissues_of(tissues, source);
      py::gil_scoped_release unlocked;
      m_simulator = std::make_unique<UltrasoundSimulator>(*m_mesh, *m_volumes[0],
                                                          ct.is_none() ? AnatomyKind::Labels : AnatomyKind::Ct,
                                                          *m_volumes[1], std::move(table), probe, settings);
    }
  }

  PyUltrasoundFrame render(const py::object& pose, const py::object& deformed_nodes) {
    const ProbePose p = pose_of(pose, "UltrasoundSimulator.render");
    PointArray nodes;
    const std::span<const Vec3> x =
        deformed_or_rest(deformed_nodes, *m_mesh, nodes, "UltrasoundSimulator.render: deformed_nodes");
    const Probe::Grid grid = m_simulator->probe().grid();
    FrameArrays images(grid.width, grid.height);
    PyUltrasoundFrame out;
    SliceStats stats;
    {
      py::gil_scoped_release unlocked;
      const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
      const UltrasoundFrame& frame = m_simulator->render(p, x);
      images.fill(frame);
      stats = frame.stats;
      out.plane = frame.plane;
      out.slice_seconds = frame.slice_seconds;
      out.acoustic_seconds = frame.acoustic_seconds;
      out.display_seconds = frame.display_seconds;
    }
    out.grey = images.grey, out.envelope = images.envelope, out.element_ids = images.element_ids;
    out.stats = stats_dict(stats);
    return out;
  }

  // `frames` renders in a C++ loop: each one's seconds, the reference render()'s own time is
  // measured against (docs/python.md).
  std::vector<double> time_renders(const py::object& pose, const py::object& deformed_nodes, int frames) {
    if (frames < 1)
      throw InputError(fmt::format("UltrasoundSimulator.time_renders: {} frames: give 1 or more", frames));
    const ProbePose p = pose_of(pose, "UltrasoundSimulator.time_renders");
    const PointArray nodes = as_points(deformed_nodes, m_mesh->num_nodes(), "time_renders: deformed_nodes");
    const std::span<const Vec3> x = positions_in(nodes);
    std::vector<double> seconds;
    py::gil_scoped_release unlocked;
    const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
    for (int f = 0; f < frames; ++f) {
      const auto start = std::chrono::steady_clock::now();
      m_simulator->render(p, x);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return seconds;
  }

  const UltrasoundSimulator& simulator() const { return *m_simulator; }
  // As it was given: the simulator's own probe moves to each frame's pose, under the render lock.
  const Probe& probe() const { return m_probe; }
  // Under the render lock, as set_display replaces it there.
  DisplayChain display() {
    py::gil_scoped_release unlocked;
    const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
    return m_simulator->display();
  }
  void set_display(const py::object& display) {
    DisplayChain chain = display_of(display, "UltrasoundSimulator.set_display");
    py::gil_scoped_release unlocked;  // a frame being rendered finishes first: others run meanwhile
    const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
    m_simulator->set_display(std::move(chain));
  }

 private:
  std::shared_ptr<const Mesh> m_mesh;
  Probe m_probe;
  std::vector<std::shared_ptr<Volume>> m_volumes;
  std::unique_ptr<UltrasoundSimulator> m_simulator;
  std::mutex m_busy;
};

// A voxel-wise factor: a number, or a volume sampled at the voxel nearest each point.
std::function<double(const Vec3&)> field_of(const py::object& value, const char* what) {
  if (value.is_none()) return [](const Vec3&) { return 1.0; };
  if (py::isinstance<Volume>(value)) {
    std::shared_ptr<Volume> v = value.cast<std::shared_ptr<Volume>>();
    return [v](const Vec3& x) { return static_cast<double>(v->nearest_value(x)); };
  }
  double constant = 0;
  try {
    constant = value.cast<double>();
  } catch (const py::cast_error&) {
    throw InputError(fmt::format("make_speckle_envelope: {} must be a number or a Volume", what));
  }
  return [constant](const Vec3&) { return constant; };
}

SpeckleVolumeOptions speckle_options(const Vec3& origin, const Vec3& spacing, const Index3& size, const Mat3& direction,
                                     const Vec3& psf_sigma, std::uint64_t seed, const py::object& echogenicity,
                                     const py::object& scatterer_density, bool progress) {
  SpeckleVolumeOptions o;
  o.geometry.origin = origin, o.geometry.spacing = spacing, o.geometry.size = size, o.geometry.direction = direction;
  o.psf_sigma = psf_sigma;
  o.seed = seed;
  o.echogenicity = field_of(echogenicity, "echogenicity");
  o.scatterer_density = field_of(scatterer_density, "scatterer_density");
  if (progress) o.progress = [report = tenths_on_stderr("")](double f) mutable { report("synthesizing speckle", f); };
  return o;
}

}  // namespace

void bind_modalities(py::module_& m) {
  py::class_<DisplayChain>(m, "DisplayChain",
                           "A scanner's display chain, echo envelope to 8-bit grey: decompression, TGC, gain, log "
                           "compression and grey map, in that order.")
      .def(py::init([](const py::object& display) { return display_of(display, "DisplayChain"); }),
           py::arg("display") = py::none(),
           "From a scene's \"display\" section as a dict (decompress_db, tgc [[depth_mm, dB], ...], gain_db, "
           "dynamic_range_db, grey_map [[level, grey], ...], background), with a scene's defaults: gain_db "
           "-dynamic_range_db / 2, so a synthetic envelope's median shows at mid grey.")
      .def_property_readonly(
          "steps",
          [](const DisplayChain& c) {
            py::list steps;
            for (const DisplayStep& s : c.steps()) steps.append(step_dict(s));
            return steps;
          },
          "the steps in order, each a dict with its name under \"step\"")
      .def_property_readonly("background", &DisplayChain::background, "the grey outside the field of view")
      .def("level", &DisplayChain::level, py::arg("value"), py::arg("depth_mm") = 0.0,
           "the display level (0..1) of an envelope (or of a grey, after a decompression) at depth_mm along its beam")
      .def("grey", &DisplayChain::grey, py::arg("value"), py::arg("depth_mm") = 0.0, "the grey of that level")
      .def(
          "gain_map",
          [](const DisplayChain& c, const py::handle& depth_mm) {
            const auto depth = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(depth_mm);
            if (!depth) throw InputError("DisplayChain.gain_map: depth_mm must be an array of depths (mm)");
            std::vector<float> gains = c.gain_map({depth.data(), static_cast<std::size_t>(depth.size())});
            std::vector<py::ssize_t> shape(depth.shape(), depth.shape() + depth.ndim());
            return owned_array(std::move(gains), shape);
          },
          py::arg("depth_mm"), "the summed gains (overall and TGC, dB) at each depth, in its shape")
      .def("apply", &apply_display, py::arg("values"), py::arg("depth_mm"), py::arg("field_of_view") = py::none(),
           py::arg("threads") = 0,
           "Every pixel of (height, width) `values` (envelopes) at `depth_mm` (the same shape) to uint8 greys; the "
           "background outside `field_of_view` ((height, width) bool; None: everywhere). As a simulator's frames "
           "get it: DisplayChain(d).apply(frame.envelope, sim.depth_mm, sim.field_of_view) is frame.grey.")
      .def("__repr__", [](const DisplayChain& c) {
        std::string names;
        for (const DisplayStep& s : c.steps()) names += (names.empty() ? "" : ", ") + std::string(display_step_name(s));
        return fmt::format("<warpslice.DisplayChain: {}>", names);
      });

  py::class_<PyUltrasoundFrame>(m, "UltrasoundFrame", "One B-mode frame: numpy arrays of its own.")
      .def_readonly("grey", &PyUltrasoundFrame::grey, "(height, width) uint8: the display")
      .def_readonly("envelope", &PyUltrasoundFrame::envelope,
                    "(height, width) float32: before the display chain (0 outside the field of view)")
      .def_readonly("element_ids", &PyUltrasoundFrame::element_ids,
                    "(height, width) int32: the central sample plane's elements (-3 outside the field of view)")
      .def_readonly("stats", &PyUltrasoundFrame::stats, "the central sample plane's slice counts")
      .def_readonly("plane", &PyUltrasoundFrame::plane, "the image plane of the probe at its pose")
      .def_readonly("slice_seconds", &PyUltrasoundFrame::slice_seconds)
      .def_readonly("acoustic_seconds", &PyUltrasoundFrame::acoustic_seconds)
      .def_readonly("display_seconds", &PyUltrasoundFrame::display_seconds);

  py::class_<PyUltrasoundSimulator>(m, "UltrasoundSimulator",
                                    "B-mode frames of a probe through a deformed mesh, from an echo volume or from "
                                    "anatomy (CT in HU, or labels) with a speckle envelope volume.")
      .def(py::init<const PyMesh&, const Probe&, const py::object&, const py::object&, const py::object&,
                    const py::object&, const py::object&, const py::object&, const py::object&>(),
           py::arg("mesh"), py::arg("probe"), py::kw_only(), py::arg("echo") = py::none(), py::arg("ct") = py::none(),
           py::arg("labels") = py::none(), py::arg("speckle") = py::none(), py::arg("tissues") = py::none(),
           py::arg("ultrasound") = py::none(), py::arg("display") = py::none(),
           "One source, as a scene's \"source\": `echo` (an envelope or B-mode Volume), or `ct` / `labels` with a "
           "`speckle` envelope Volume and `tissues` (a tissue table dict or JSON file; default table). `ultrasound` "
           "and `display` are a scene's sections as dicts, with its defaults (`display` may be a DisplayChain). The "
           "probe's shape and sizes are fixed here; its pose comes with each frame.")
      .def("render", &PyUltrasoundSimulator::render, py::arg("pose"), py::arg("deformed_nodes") = py::none(),
           "The frame of the probe at `pose` ({centre, axis, lateral}, or a Probe's pose) through the mesh at "
           "`deformed_nodes` ((n, 3) mm; None: at rest). The GIL is released while it renders.")
      .def("time_renders", &PyUltrasoundSimulator::time_renders, py::arg("pose"), py::arg("deformed_nodes"),
           py::arg("frames"),
           "Seconds of each of `frames` renders timed in a C++ loop: the C++ cost that render()'s is compared with.")
      .def_property_readonly("probe", &PyUltrasoundSimulator::probe,
                             "the probe as it was given (its shape and sizes; its pose then)")
      .def_property_readonly(
          "field_of_view", [](const PyUltrasoundSimulator& s) { return mask_array(s.simulator().field_of_view()); },
          "(height, width) bool")
      .def_property_readonly(
          "depth_mm",
          [](const PyUltrasoundSimulator& s) {
            const PixelMask& fov = s.simulator().field_of_view();
            return image_copy<float>(s.simulator().pixel_depths(), fov.width(), fov.height());
          },
          "(height, width) float32: each pixel's depth along its beam, where TGC is evaluated (NaN where nothing is "
          "sampled)")
      .def_property_readonly(
          "sample_offsets",
          [](const PyUltrasoundSimulator& s) {
            const auto o = s.simulator().sample_offsets();
            return std::vector<double>(o.begin(), o.end());
          },
          "the elevational beam's sample planes, offsets along the normal (mm)")
      .def_property_readonly("display", &PyUltrasoundSimulator::display, "the display chain of the frames to come")
      .def("set_display", &PyUltrasoundSimulator::set_display, py::arg("display"),
           "Another display chain (a DisplayChain, or a scene's \"display\" dict, which replaces the whole chain: "
           "merge a change into the dict it was built from) for the frames to come: only the gains per pixel are "
           "recomputed.");

  py::class_<WindowLevel>(m, "WindowLevel",
                          "CT and MR display: level - window/2 .. level + window/2 onto black .. white, clamped.")
      .def(py::init([](double window, double level) {
             const WindowLevel w{window, level};
             w.validate("WindowLevel");
             return w;
           }),
           py::arg("window"), py::arg("level"))
      .def_static("preset", &ct_window_preset, py::arg("name"),
                  "OHIF's CT presets: ct-brain, ct-soft-tissue, ct-lung, ct-bone (`slice --window-preset`)")
      .def_static(
          "percentile",
          [](const Volume& volume, double low_percent, double high_percent) {
            py::gil_scoped_release unlocked;
            return percentile_window(volume, low_percent, high_percent);
          },
          py::arg("volume"), py::arg("low_percent") = 1.0, py::arg("high_percent") = 99.0,
          "The window between two percentiles of the whole volume's voxels, so every frame gets the same one (MR; "
          "`slice --window-preset mr` is 1-99 %)")
      .def_readonly("window", &WindowLevel::window)
      .def_readonly("level", &WindowLevel::level)
      .def_property_readonly(
          "low", [](const WindowLevel& w) { return w.display().low; }, "the value shown black (write_image's low)")
      .def_property_readonly(
          "high", [](const WindowLevel& w) { return w.display().high; }, "the value shown white (write_image's high)")
      .def(
          "apply",
          [](const WindowLevel& wl, const py::handle& image) {
            const FloatImage2 v = float_image(image, "WindowLevel.apply");
            std::vector<std::uint8_t> grey =
                windowed_grey({v.data(), static_cast<std::size_t>(v.size())}, wl.display(), "WindowLevel.apply");
            return owned_array(std::move(grey), {v.shape(0), v.shape(1)});
          },
          py::arg("image"),
          "A (height, width) image (HU, MR intensity) to uint8 greys, as `slice --window/--level` writes its PNG "
          "(non-finite values black)")
      .def("__repr__",
           [](const WindowLevel& w) { return fmt::format("<warpslice.WindowLevel: W{} L{}>", w.window, w.level); });
  m.def("ct_window_presets", &ct_window_preset_names, "the names WindowLevel.preset takes");

  m.def(
      "make_speckle_envelope",
      [](const Vec3& origin, const Vec3& spacing, const Index3& size, const Mat3& direction, const Vec3& psf_sigma,
         std::uint64_t seed, const py::object& echogenicity, const py::object& scatterer_density, bool progress) {
        const SpeckleVolumeOptions o = speckle_options(origin, spacing, size, direction, psf_sigma, seed, echogenicity,
                                                       scatterer_density, progress);
        py::gil_scoped_release unlocked;
        return std::make_shared<Volume>(make_speckle_envelope(o));
      },
      py::arg("origin"), py::arg("spacing"), py::arg("size"), py::arg("direction") = Mat3::Identity(),
      py::arg("psf_sigma") = Vec3(0.35, 0.8, 0.2), py::arg("seed") = 20090101, py::arg("echogenicity") = py::none(),
      py::arg("scatterer_density") = py::none(), py::arg("progress") = false,
      "A float32 speckle envelope volume (median 1) on the grid of `size` (i, j, k) voxels: random scatterers "
      "convolved with a Gaussian PSF (`psf_sigma`, mm per voxel axis) and envelope-detected. `echogenicity` and "
      "`scatterer_density` are numbers or Volumes, sampled at the voxel nearest each point. A scene's synthesized "
      "speckle is this with psf_sigma (0.35, 0.8, 0.35), its source's seed (1 unless given) and a density Volume "
      "of its tissues' scatterer_density over the anatomy, on the grid of its output.speckle_volume: bit for bit "
      "where float32 holds the densities exactly. `progress` prints to the process's stderr. The GIL is "
      "released.");
  m.def(
      "make_speckle_volume",
      [](const Vec3& origin, const Vec3& spacing, const Index3& size, const Mat3& direction, const Vec3& psf_sigma,
         std::uint64_t seed, const py::object& echogenicity, const py::object& scatterer_density,
         const py::object& display, bool progress) {
        const SpeckleVolumeOptions o = speckle_options(origin, spacing, size, direction, psf_sigma, seed, echogenicity,
                                                       scatterer_density, progress);
        const DisplayChain chain =
            display.is_none() ? speckle_volume_display() : display_of(display, "make_speckle_volume: display");
        py::gil_scoped_release unlocked;
        return std::make_shared<Volume>(make_speckle_volume(o, chain));
      },
      py::arg("origin"), py::arg("spacing"), py::arg("size"), py::arg("direction") = Mat3::Identity(),
      py::arg("psf_sigma") = Vec3(0.35, 0.8, 0.2), py::arg("seed") = 20090101, py::arg("echogenicity") = py::none(),
      py::arg("scatterer_density") = py::none(), py::arg("display") = py::none(), py::arg("progress") = false,
      "make_speckle_envelope through a display chain (default: 50 dB, the median at level 0.45): a uint8 B-mode "
      "volume.");
}

}  // namespace warpslice::python
