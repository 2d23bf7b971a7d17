// The slicer: image planes, and slices of deformed meshes over one or more co-registered volumes,
// as numpy arrays the same values as the CLI's, bit for bit. The GIL is released while slicing.
#include <chrono>
#include <mutex>

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/io/image_file.hpp"
#include "warpslice/io/plane_file.hpp"
#include "warpslice/modalities/probe.hpp"
#include "warpslice/modalities/probe_file.hpp"

namespace warpslice::python {
namespace {

Interpolation interpolation_of(const std::string& name) {
  if (const auto i = value_named(kInterpolationNames, name)) return *i;
  throw InputError(fmt::format("slice: interpolation \"{}\": use {}", name, name_list(kInterpolationNames)));
}

SlabMode slab_mode_of(const std::string& name) {
  if (const auto mode = value_named(kSlabModeNames, name)) return *mode;
  throw InputError(fmt::format("slice: slab mode \"{}\": use {}", name, name_list(kSlabModeNames)));
}

struct SliceResult {
  py::object image, further_images, element_ids, rest_points;
  py::dict stats;
};

// The slicer with what it keeps references to: the mesh and the volumes live as long as it does.
class PySlicer {
 public:
  PySlicer(const PyMesh& mesh, std::vector<std::shared_ptr<Volume>> volumes)
      : m_mesh(mesh.mesh), m_volumes(std::move(volumes)), m_slicer(*m_mesh, pointers(m_volumes)) {}

  // `target`: an ImagePlane, or a Probe (its image plane, and its field of view as `slice --probe` takes it).
  SliceResult slice(const py::object& target, const py::object& deformed_nodes, const std::string& interpolation,
                    float background, bool element_ids, bool rest_points, int threads, bool quadratic_undeforming,
                    double map_tolerance_mm, double slab_thickness_mm, int slab_samples, const std::string& slab_mode) {
    ImagePlane plane;
    PixelMask field_of_view;
    SliceOptions options;
    if (py::isinstance<Probe>(target)) {
      const Probe& probe = target.cast<const Probe&>();
      plane = probe.image_plane();
      field_of_view = probe.field_of_view();
      options.field_of_view = &field_of_view;
    } else {
      plane = target.cast<ImagePlane>();
    }
    options.interpolation = interpolation_of(interpolation);
    options.background = background;
    options.element_ids = element_ids;
    options.rest_points = rest_points;
    options.threads = threads;
    options.quadratic_undeforming = quadratic_undeforming;
    options.map_tolerance_mm = map_tolerance_mm;
    options.slab.thickness_mm = slab_thickness_mm;
    options.slab.samples = slab_samples;
    options.slab.mode = slab_mode_of(slab_mode);
    PointArray nodes;
    const std::span<const Vec3> x = deformed_or_rest(deformed_nodes, *m_mesh, nodes, "slice: deformed_nodes");
    SliceImage image;
    SliceStats stats;
    {
      py::gil_scoped_release unlocked;
      // A slicer keeps per-frame state: calls from several threads on one slicer take turns.
      const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
      stats = m_slicer.slice(plane, x, options, image);
    }
    const py::ssize_t w = plane.size[0], h = plane.size[1];
    SliceResult r;
    r.image = owned_array(std::move(image.intensity), {h, w});
    py::list further;
    for (auto& values : image.further_intensities) further.append(owned_array(std::move(values), {h, w}));
    r.further_images = further;
    r.element_ids = element_ids ? owned_array(std::move(image.element_ids), {h, w}) : py::object(py::none());
    r.rest_points = rest_points ? owned_array(std::move(image.rest_points), {h, w, 3}) : py::object(py::none());
    r.stats = stats_dict(stats);
    return r;
  }

  // `frames` slices in a C++ loop, one image reused as a C++ caller would: each frame's seconds,
  // the reference that slice()'s own time is measured against (docs/python.md).
  std::vector<double> time_slices(const ImagePlane& plane, const py::object& deformed_nodes, int frames, int threads) {
    SliceOptions options;
    options.threads = threads;
    const PointArray nodes = as_points(deformed_nodes, m_mesh->num_nodes(), "time_slices: deformed_nodes");
    const std::span<const Vec3> x = positions_in(nodes);
    std::vector<double> seconds;
    py::gil_scoped_release unlocked;
    const std::lock_guard<std::mutex> one_frame_at_a_time(m_busy);
    SliceImage image;
    for (int f = 0; f < frames; ++f) {
      const auto start = std::chrono::steady_clock::now();
      m_slicer.slice(plane, x, options, image);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return seconds;
  }

 private:
  static std::vector<const Volume*> pointers(const std::vector<std::shared_ptr<Volume>>& volumes) {
    std::vector<const Volume*> p;
    for (const auto& v : volumes) p.push_back(v.get());
    return p;
  }
  std::shared_ptr<const Mesh> m_mesh;
  std::vector<std::shared_ptr<Volume>> m_volumes;
  Slicer m_slicer;
  std::mutex m_busy;
};

ImagePlane make_plane(const Vec3& origin, const Vec3& u, const Vec3& v, const Vec2& spacing,
                      const std::array<std::int64_t, 2>& size) {
  ImagePlane p;
  p.origin = origin, p.u = u, p.v = v, p.spacing = spacing, p.size = size;
  p.validate("ImagePlane");
  return p;
}

}  // namespace

void bind_slicer(py::module_& m) {
  py::class_<ImagePlane>(m, "ImagePlane",
                         "An image plane in the deformed space: pixel (i, j) has its centre at "
                         "origin + i * spacing[0] * u + j * spacing[1] * v (u, v orthonormal).")
      .def(py::init(&make_plane), py::arg("origin"), py::arg("u"), py::arg("v"), py::arg("spacing"), py::arg("size"))
      .def_readonly("origin", &ImagePlane::origin)
      .def_readonly("u", &ImagePlane::u)
      .def_readonly("v", &ImagePlane::v)
      .def_readonly("spacing", &ImagePlane::spacing)
      .def_readonly("size", &ImagePlane::size, "(width, height) in pixels")
      .def("to_json", &plane_to_json, "the plane as a plane file holds it")
      .def("__repr__", [](const ImagePlane& p) {
        return fmt::format("<warpslice.ImagePlane: {} x {} pixels of {} x {} mm>", p.size[0], p.size[1], p.spacing[0],
                           p.spacing[1]);
      });
  m.def("read_plane", &read_plane_file, py::arg("path"), "Reads and validates a plane file (JSON).");
  m.def(
      "write_image",
      [](const std::filesystem::path& path, const ImagePlane& plane, const py::handle& image, float low, float high) {
        const auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(image);
        if (!values || values.ndim() != 2 || values.shape(0) != plane.size[1] || values.shape(1) != plane.size[0])
          throw InputError(
              fmt::format("{}: expected a ({}, {}) image for the plane", path.string(), plane.size[1], plane.size[0]));
        const std::span<const float> pixels{values.data(), static_cast<std::size_t>(values.size())};
        py::gil_scoped_release unlocked;
        write_image_file(path, plane, pixels, {low, high});
      },
      py::arg("path"), py::arg("plane"), py::arg("image"), py::arg("low") = 0.0f, py::arg("high") = 255.0f,
      "Writes a (height, width) image of `plane` as the CLI does, by extension, atomically: .mha/.mhd (float32, "
      "with the plane's geometry), .exr (float32) or .png (8-bit: low .. high onto 0 .. 255, e.g. a "
      "WindowLevel's low and high).");

  py::class_<Probe>(m, "Probe",
                    "An ultrasound probe (linear, curvilinear, phased) at a pose: its image plane and field of view.")
      .def(py::init([](const py::dict& probe) { return parse_probe_json(json_text(probe, "probe"), "probe"); }),
           py::arg("probe"), "From the JSON of a probe file, as a dict.")
      .def("image_plane", &Probe::image_plane)
      .def_property_readonly(
          "pose", [](const Probe& p) { return pose_dict(p.pose); }, "where the face is: {centre, axis, lateral}")
      .def(
          "with_pose",
          [](const Probe& p, const py::dict& pose) {
            Probe moved = p;
            moved.pose = pose_from_dict(pose, "Probe.with_pose");
            return moved;
          },
          py::arg("pose"), "The same probe at another pose ({centre, axis, lateral}, as `pose` gives it).")
      .def(
          "field_of_view", [](const Probe& probe) { return mask_array(probe.field_of_view()); },
          "(height, width) bool: the pixels inside the probe's field of view")
      .def("to_json", &probe_to_json)
      .def("__repr__", [](const Probe& p) {
        return fmt::format("<warpslice.Probe: {}, {} mm deep>", probe_type_name(p.type()), p.depth_mm);
      });
  m.def("read_probe", &read_probe_file, py::arg("path"), "Reads and validates a probe file (JSON).");

  py::class_<SliceResult>(m, "SliceResult", "One slice: numpy arrays that own their memory (no copy was made).")
      .def_readonly("image", &SliceResult::image, "(height, width) float32 intensities of the first volume")
      .def_readonly("further_images", &SliceResult::further_images, "the other volumes' images, in order")
      .def_readonly(
          "element_ids", &SliceResult::element_ids,
          "(height, width) int32 element per pixel (-1 outside, -2 unresolved, -3 outside the field), or None")
      .def_readonly("rest_points", &SliceResult::rest_points,
                    "(height, width, 3) float64 rest positions in mm (NaN outside), or None")
      .def_readonly("stats", &SliceResult::stats, "the frame's counts (cut elements, pixels inside, Newton, ...)");

  py::class_<PySlicer>(m, "Slicer", "The exact slicer of a deformed mesh over one or more co-registered volumes.")
      .def(py::init([](const PyMesh& mesh, const py::object& volumes) {
             std::vector<std::shared_ptr<Volume>> list;
             if (py::isinstance<Volume>(volumes))
               list.push_back(volumes.cast<std::shared_ptr<Volume>>());
             else
               list = volumes.cast<std::vector<std::shared_ptr<Volume>>>();
             return std::make_unique<PySlicer>(mesh, std::move(list));
           }),
           py::arg("mesh"), py::arg("volumes"), "A slicer of `mesh` over a Volume or a list of Volumes.")
      .def("slice", &PySlicer::slice, py::arg("plane_or_probe"), py::arg("deformed_nodes") = py::none(),
           py::arg("interpolation") = "linear", py::arg("background") = 0.0f, py::arg("element_ids") = false,
           py::arg("rest_points") = false, py::arg("threads") = 0, py::arg("quadratic_undeforming") = false,
           py::arg("map_tolerance_mm") = 1e-9, py::arg("slab_thickness_mm") = 0.0, py::arg("slab_samples") = 1,
           py::arg("slab_mode") = "mean",
           "Slices an ImagePlane (or a Probe's plane, within its field of view: element id -3 and 0 outside) through "
           "the mesh at `deformed_nodes` ((n, 3) mm; None: the rest mesh). The GIL is "
           "released while it runs: Python threads slice in parallel on their own Slicers (calls on one Slicer "
           "take turns).")
      .def(
          "slice_planes",
          [](PySlicer& slicer, const py::list& planes, const py::object& deformed_nodes, const py::kwargs& options) {
            // As Slicer::slice_planes: each image the one its plane alone gives (a biplane probe,
            // orthogonal views of one deformed state).
            py::list results;
            const py::object slice = py::cast(slicer, py::return_value_policy::reference).attr("slice");
            for (const py::handle plane : planes) results.append(slice(plane, deformed_nodes, **options));
            return results;
          },
          py::arg("planes"), py::arg("deformed_nodes") = py::none(),
          "slice() of each plane or probe in `planes` through one deformed state, with the same options: a list of "
          "SliceResults.")
      .def("time_slices", &PySlicer::time_slices, py::arg("plane"), py::arg("deformed_nodes"), py::arg("frames"),
           py::arg("threads") = 1,
           "Seconds of each of `frames` slices (linear interpolation) timed in a C++ loop that reuses one image: "
           "the C++ cost that slice()'s is compared with.");
}

}  // namespace warpslice::python
