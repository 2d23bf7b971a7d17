// The warpslice Python module (_warpslice, imported by the warpslice package): meshes, volumes,
// the slicer and the deformation models on numpy arrays.
#include "bindings.hpp"

#include <fmt/format.h>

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

py::array_t<double, py::array::c_style | py::array::forcecast> as_points(const py::handle& points, std::size_t n,
                                                                         const char* what) {
  auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(points);
  if (!array || array.ndim() != 2 || array.shape(1) != 3 || static_cast<std::size_t>(array.shape(0)) != n)
    throw InputError(fmt::format("{}: expected an (n, 3) array of {} positions, one per mesh node", what, n));
  return array;
}

void bind_errors(py::module_& m) {
  // The library's one-line messages, as Python exceptions: bad input is a ValueError, as numpy's is.
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  // A file that cannot be opened, read or written is an OSError, as Python's own.
  py::register_exception<IoError>(m, "IoError", PyExc_OSError);
}

}  // namespace warpslice::python

PYBIND11_MODULE(_warpslice, m) {
  using namespace warpslice::python;
  m.doc() = "warpslice: exact images of deformed tissue (the C++ library's Python binding)";
  bind_errors(m);
  bind_meshes(m);
  bind_volumes(m);
  bind_slicer(m);
  bind_models(m);
#ifdef WARPSLICE_PYTHON_SCENES
  bind_scenes(m);
#endif
}
