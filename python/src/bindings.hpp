#pragma once
// Private to the Python module: one bind_* per concept, and the numpy views they share.
#include <memory>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "warpslice/core/mesh.hpp"
#include "warpslice/core/volume.hpp"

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

/// (n, 3) float64 positions as the library's Vec3s, without a copy where the array is already
/// C-contiguous float64 (else converted once); throws InputError naming `what` on a wrong shape.
py::array_t<double, py::array::c_style | py::array::forcecast> as_points(const py::handle& points, std::size_t n,
                                                                         const char* what);

void bind_errors(py::module_& m);
void bind_meshes(py::module_& m);
void bind_volumes(py::module_& m);
void bind_slicer(py::module_& m);
void bind_models(py::module_& m);
void bind_scenes(py::module_& m);  // where the scene player is built (it needs the apps)

}  // namespace warpslice::python
