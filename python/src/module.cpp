// The warpslice Python module (_warpslice, imported by the warpslice package): meshes, volumes,
// the slicer and the deformation models on numpy arrays.
#include "bindings.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice::python {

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
  bind_scenes(m);
  bind_modalities(m);
}
