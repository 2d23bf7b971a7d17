// Meshes: read from and written to every mesh format the library knows, their nodes and
// connectivity as numpy views.
#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/mesh_file.hpp"

namespace warpslice::python {
namespace {

PyMesh read_mesh(const std::filesystem::path& path) {
  UnstructuredGrid grid;
  std::shared_ptr<const Mesh> mesh;
  {
    py::gil_scoped_release unlocked;
    grid = read_mesh_file(path);
    mesh = std::make_shared<const Mesh>(Mesh::from_grid(grid, path.string()));
  }
  return {std::move(mesh), std::move(grid)};
}

// The mesh's grid with `displacement` (n, 3) as point data, as `deform` writes it.
void write_mesh(const std::filesystem::path& path, const PyMesh& m, const py::object& displacement) {
  UnstructuredGrid grid = to_unstructured_grid(*m.mesh);
  for (const auto& [name, array] : m.grid.point_data) grid.point_data[name] = array;
  if (!displacement.is_none()) {
    const auto u = as_points(displacement, m.mesh->num_nodes(), "write_mesh: displacement");
    DataArray& d = grid.point_data["displacement"];
    d.components = 3;
    d.values.assign(u.data(), u.data() + u.size());
  }
  py::gil_scoped_release unlocked;
  write_mesh_file(path, grid);
}

}  // namespace

void bind_meshes(py::module_& m) {
  py::class_<PyMesh>(m, "Mesh",
                     "A validated volume mesh in its rest configuration (any element type, or a "
                     "conforming mix of the linear ones), with the point data of its file.")
      .def_property_readonly(
          "rest_nodes",
          [](py::object self) {
            const PyMesh& p = self.cast<const PyMesh&>();
            return rows_view(p.mesh->rest_nodes().data()->data(), p.mesh->num_nodes(), 3, self);
          },
          "(n, 3) float64 rest positions in mm, a read-only view (no copy)")
      .def_property_readonly(
          "connectivity",
          [](py::object self) {
            const PyMesh& p = self.cast<const PyMesh&>();
            const auto c = p.mesh->connectivity();
            py::array_t<std::int32_t> view({c.size()}, {sizeof(std::int32_t)}, c.data(), self);
            make_read_only(view);
            return view;
          },
          "every element's node ids in VTK order, one after the other (int32, a read-only view)")
      .def_property_readonly(
          "element_types",
          [](const PyMesh& p) {
            std::vector<std::string> types;
            types.reserve(p.mesh->num_elements());
            for (std::size_t e = 0; e < p.mesh->num_elements(); ++e)
              types.emplace_back(element_type_name(p.mesh->element_type(e)));
            return types;
          },
          "each element's type: 'linear tet', '10-node tet', 'hexahedron', 'wedge' or 'pyramid'")
      .def_property_readonly(
          "vtk_cell_types",
          [](const PyMesh& p) {
            py::array_t<std::uint8_t> types(static_cast<py::ssize_t>(p.mesh->num_elements()));
            auto t = types.mutable_unchecked<1>();
            for (std::size_t e = 0; e < p.mesh->num_elements(); ++e)
              t(static_cast<py::ssize_t>(e)) = static_cast<std::uint8_t>(vtk_cell_type(p.mesh->element_type(e)));
            return types;
          },
          "each element's VTK cell type (10, 24, 12, 13, 14), a new array")
      .def_property_readonly(
          "labels",
          [](const PyMesh& p) { return std::vector<std::int32_t>(p.mesh->labels().begin(), p.mesh->labels().end()); },
          "per-element material ids (empty when the file had none)")
      .def_property_readonly("num_nodes", [](const PyMesh& p) { return p.mesh->num_nodes(); })
      .def_property_readonly("num_elements", [](const PyMesh& p) { return p.mesh->num_elements(); })
      .def_property_readonly("is_mixed", [](const PyMesh& p) { return p.mesh->is_mixed(); })
      .def_property_readonly(
          "description", [](const PyMesh& p) { return describe_elements(*p.mesh); },
          "'hexahedra', or 'mixed elements (...)' with the count of each type")
      .def(
          "point_data",
          [](const PyMesh& p, const std::string& name) -> py::object {
            const auto it = p.grid.point_data.find(name);
            if (it == p.grid.point_data.end()) return py::none();
            const DataArray& a = it->second;
            py::array_t<double> out({a.num_tuples(), static_cast<std::size_t>(a.components)});
            std::copy(a.values.begin(), a.values.end(), out.mutable_data());
            return out;
          },
          py::arg("name"), "the file's point data `name` as an (n, components) array (a copy), or None")
      .def("__repr__", [](const PyMesh& p) {
        return fmt::format("<warpslice.Mesh: {} nodes, {} {}>", p.mesh->num_nodes(), p.mesh->num_elements(),
                           describe_elements(*p.mesh));
      });
  m.def("read_mesh", &read_mesh, py::arg("path"),
        "Reads a mesh (.vtu, .vtk, .msh, TetGen .node/.ele) and validates it; the file's point data is kept.");
  m.def("write_mesh", &write_mesh, py::arg("path"), py::arg("mesh"), py::arg("displacement") = py::none(),
        "Writes the mesh (by extension: .vtu, .vtk, .msh) atomically, with `displacement` ((n, 3), mm) as point "
        "data 'displacement' if given.");
}

}  // namespace warpslice::python
