#pragma once
// Private to the Python module: one bind_* per concept, and the numpy views they share.
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "warpslice/core/mesh.hpp"
#include "warpslice/core/pixel_mask.hpp"
#include "warpslice/core/probe_pose.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/core/volume.hpp"
#include "warpslice/modalities/ultrasound_simulator.hpp"

namespace warpslice::python {

namespace py = pybind11;

/// A mesh as Python holds it: shared by every slicer and model made from it, so that none
/// outlives it; the point data of the file it came from (a displacement, ...) kept beside it.
struct PyMesh {
  std::shared_ptr<const Mesh> mesh;
  UnstructuredGrid grid;  // the file's grid: cell and point data for setup files and writing back
};

/// Marks an array read-only: a view of the library's own data must not be written through.
void make_read_only(py::array& array);

/// A read-only numpy view of `count` rows of `columns` doubles at `data`, kept alive by `owner`.
py::array_t<double> rows_view(const double* data, std::size_t count, std::size_t columns, py::handle owner);

using PointArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// (n, 3) float64 positions as the library's Vec3s, without a copy where the array is already
/// C-contiguous float64 (else converted once); throws InputError naming `what` on a wrong shape.
PointArray as_points(const py::handle& points, std::size_t n, const char* what);

/// The rows of `points` (from as_points) as the library's positions, viewing its memory.
std::span<const Vec3> positions_in(const PointArray& points);

/// A mesh's node positions for a frame: `deformed_nodes` (held in `keep`, which the span views),
/// or the rest nodes for None.
std::span<const Vec3> deformed_or_rest(const py::object& deformed_nodes, const Mesh& mesh, PointArray& keep,
                                       const char* what);

/// A vector's storage handed to numpy, which frees it with the array: no copy.
template <class T>
py::array owned_array(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

/// A new (height, width) array of a row-major image's values.
template <class T>
py::array image_copy(std::span<const T> values, std::int64_t width, std::int64_t height) {
  py::array_t<T> out({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width)});
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

/// A B-mode frame's images as new (height, width) arrays: made while the GIL is held, then filled
/// once from a frame its renderer reuses (under the renderer's lock, the GIL released).
struct FrameArrays {
  FrameArrays(std::int64_t width, std::int64_t height);
  void fill(const UltrasoundFrame& frame);
  py::array_t<std::uint8_t> grey;
  py::array_t<float> envelope;
  py::array_t<std::int32_t> element_ids;
};

/// Progress in whole tens of percent on stderr, a line each ("{prefix}{label}: 40 %"), as a log
/// keeps it.
std::function<void(const std::string&, double)> tenths_on_stderr(std::string prefix);

/// A dict, list or number as JSON text, for the library's JSON readers (the same schema as its
/// files); numpy values become the numbers and lists they hold. InputError naming `what` for a
/// value JSON cannot hold (NaN, an object).
std::string json_text(const py::handle& object, const std::string& what);

/// A slice's counts as a dict (cut elements, pixels inside, Newton iterations, ...).
py::dict stats_dict(const SliceStats& stats);

/// A probe pose as {"centre", "axis", "lateral"} lists, and back (InputError naming `what` for a
/// missing key or a pose that is not orthonormal).
py::dict pose_dict(const ProbePose& pose);
ProbePose pose_from_dict(const py::handle& pose, const std::string& what);

/// A pixel mask as a (height, width) bool array, and back (InputError naming `what` on a wrong shape).
py::array_t<bool> mask_array(const PixelMask& mask);
PixelMask mask_from_array(const py::handle& array, std::int64_t width, std::int64_t height, const std::string& what);

void bind_errors(py::module_& m);
void bind_meshes(py::module_& m);
void bind_volumes(py::module_& m);
void bind_slicer(py::module_& m);
void bind_models(py::module_& m);
void bind_scenes(py::module_& m);      // where the scene player is built (it needs the apps)
void bind_modalities(py::module_& m);  // ultrasound, CT/MR display: their settings are a scene's

}  // namespace warpslice::python
