// The conversions the bindings share: numpy views of the library's data, positions in, poses,
// pixel masks and dicts both ways.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <fmt/format.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice::python {

void make_read_only(py::array& array) {
  py::detail::array_proxy(array.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
}

py::array_t<double> rows_view(const double* data, std::size_t count, std::size_t columns, py::handle owner) {
  py::array_t<double> view({count, columns}, {columns * sizeof(double), sizeof(double)}, data, owner);
  make_read_only(view);
  return view;
}

PointArray as_points(const py::handle& points, std::size_t n, const char* what) {
  auto array = PointArray::ensure(points);
  if (!array || array.ndim() != 2 || array.shape(1) != 3 || static_cast<std::size_t>(array.shape(0)) != n)
    throw InputError(fmt::format("{}: expected an (n, 3) array of {} positions, one per mesh node", what, n));
  return array;
}

std::span<const Vec3> positions_in(const PointArray& points) {
  // Vec3 is three packed doubles: the array's rows are the library's positions.
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  return {reinterpret_cast<const Vec3*>(points.data()), static_cast<std::size_t>(points.shape(0))};
}

std::span<const Vec3> deformed_or_rest(const py::object& deformed_nodes, const Mesh& mesh, PointArray& keep,
                                       const char* what) {
  if (deformed_nodes.is_none()) return mesh.rest_nodes();
  keep = as_points(deformed_nodes, mesh.num_nodes(), what);
  return positions_in(keep);
}

FrameArrays::FrameArrays(std::int64_t width, std::int64_t height)
    : grey({height, width}), envelope({height, width}), element_ids({height, width}) {}

void FrameArrays::fill(const UltrasoundFrame& frame) {
  if (frame.grey.size() != static_cast<std::size_t>(grey.size()))
    throw std::logic_error(fmt::format("FrameArrays: a {} x {} frame for {} x {} arrays", frame.plane.size[0],
                                       frame.plane.size[1], grey.shape(1), grey.shape(0)));
  std::copy(frame.grey.begin(), frame.grey.end(), grey.mutable_data());
  std::copy(frame.envelope.begin(), frame.envelope.end(), envelope.mutable_data());
  std::copy(frame.element_ids.begin(), frame.element_ids.end(), element_ids.mutable_data());
}

std::function<void(const std::string&, double)> tenths_on_stderr(std::string prefix) {
  return
      [prefix = std::move(prefix), label = std::string(), last = -1](const std::string& step, double fraction) mutable {
        const int tenth = static_cast<int>(std::floor(fraction * 10.0));
        if (step == label && tenth == last) return;
        label = step, last = tenth;
        std::fprintf(stderr, "%s%s: %d %%\n", prefix.c_str(), step.c_str(), tenth * 10);
      };
}

std::string json_text(const py::handle& object, const std::string& what) {
  // numpy scalars and arrays as the numbers and lists they hold; NaN and infinity are not JSON.
  const py::cpp_function plain([](const py::handle& value) -> py::object {
    if (py::hasattr(value, "tolist")) return value.attr("tolist")();
    throw py::type_error(
        fmt::format("{} is not a JSON value", py::str(py::type::handle_of(value)).cast<std::string>()));
  });
  try {
    return py::module_::import("json")
        .attr("dumps")(object, py::arg("allow_nan") = false, py::arg("default") = plain)
        .cast<std::string>();
  } catch (py::error_already_set& e) {
    if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
    throw InputError(fmt::format("{}: not JSON: {}", what, py::str(e.value()).cast<std::string>()));
  }
}

py::dict stats_dict(const SliceStats& s) {
  py::dict d;
  d["cut_elements"] = s.cut_elements;
  d["visited_elements"] = s.visited_elements;
  d["inverted_elements"] = s.inverted_elements;
  d["pixels_inside"] = s.pixels_inside;
  d["hull_searched_elements"] = s.hull_searched_elements;
  d["hull_pixels"] = s.hull_pixels;
  d["newton_iterations"] = s.newton_iterations;
  d["max_newton_iterations"] = s.max_newton_iterations;
  d["reassigned_pixels"] = s.reassigned_pixels;
  d["unresolved_pixels"] = s.unresolved_pixels;
  return d;
}

py::dict pose_dict(const ProbePose& pose) {
  py::dict d;
  d["centre"] = std::vector<double>{pose.centre.x(), pose.centre.y(), pose.centre.z()};
  d["axis"] = std::vector<double>{pose.axis.x(), pose.axis.y(), pose.axis.z()};
  d["lateral"] = std::vector<double>{pose.lateral.x(), pose.lateral.y(), pose.lateral.z()};
  return d;
}

ProbePose pose_from_dict(const py::handle& pose, const std::string& what) {
  if (!py::isinstance<py::dict>(pose))
    throw InputError(fmt::format("{}: a pose is a dict of centre, axis and lateral", what));
  const auto d = py::reinterpret_borrow<py::dict>(pose);
  const auto vector = [&](const char* key) {
    if (!d.contains(key)) throw InputError(fmt::format("{}: the pose has no \"{}\"", what, key));
    std::vector<double> v;
    try {
      v = d[key].cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      throw InputError(fmt::format("{}: pose \"{}\" must be three numbers", what, key));
    }
    if (v.size() != 3) throw InputError(fmt::format("{}: pose \"{}\" must be three numbers", what, key));
    return Vec3(v[0], v[1], v[2]);
  };
  ProbePose p;
  p.centre = vector("centre"), p.axis = vector("axis"), p.lateral = vector("lateral");
  for (const auto& [key, value] : d)
    if (const std::string k = py::str(key).cast<std::string>(); k != "centre" && k != "axis" && k != "lateral")
      throw InputError(fmt::format("{}: unknown pose key \"{}\" (expected centre, axis, lateral)", what, k));
  p.validate(what);
  return p;
}

py::array_t<bool> mask_array(const PixelMask& mask) {
  py::array_t<bool> out({static_cast<py::ssize_t>(mask.height()), static_cast<py::ssize_t>(mask.width())});
  std::fill_n(out.mutable_data(), out.size(), false);
  auto o = out.mutable_unchecked<2>();
  for (std::int64_t j = 0; j < mask.height(); ++j)
    for (const PixelMask::Span& span : mask.row(j))
      for (std::int64_t i = span.begin; i < span.end; ++i) o(j, i) = true;
  return out;
}

PixelMask mask_from_array(const py::handle& array, std::int64_t width, std::int64_t height, const std::string& what) {
  const auto mask = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!mask || mask.ndim() != 2 || mask.shape(0) != height || mask.shape(1) != width)
    throw InputError(fmt::format("{}: expected a ({}, {}) bool mask", what, height, width));
  const bool* inside = mask.data();
  return PixelMask::from_predicate(width, height,
                                   [&](std::int64_t i, std::int64_t j) { return inside[j * width + i]; });
}

}  // namespace warpslice::python
