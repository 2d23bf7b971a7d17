// Deformation models by name, set up from a setup file or the same JSON as a dict: solve() and
// the displacements as an (n, 3) view. The GIL is released while a model solves.
#include <mutex>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/models/model_factory.hpp"
#include "warpslice/models/setup_file.hpp"

namespace warpslice::python {
namespace {

VolumetricIntegration integration_of(const std::string& name) {
  if (const auto i = value_named(kVolumetricIntegrationNames, name)) return *i;
  throw InputError(fmt::format("Model: integration \"{}\": use {}", name, name_list(kVolumetricIntegrationNames)));
}

// A model with what it keeps references to: its mesh and its setup's materials.
class PyModel {
 public:
  PyModel(const std::string& name, const PyMesh& mesh, const py::object& setup, const std::string& integration)
      : m_mesh(mesh.mesh), m_setup(parse(mesh, setup)) {
    m_model = make_deformation_model(name, *m_mesh, m_setup.materials, integration_of(integration));
    m_model->set_boundary_conditions(m_setup.conditions);
  }

  py::dict solve() {
    SolveReport report;
    {
      py::gil_scoped_release unlocked;
      const std::lock_guard<std::mutex> one_solve_at_a_time(m_busy);
      report = m_model->solve();
    }
    py::dict d;
    d["converged"] = report.converged;
    d["iterations"] = report.iterations;
    d["residual"] = report.residual;
    d["seconds"] = report.seconds;
    d["message"] = report.message;
    return d;
  }
  const DeformationSource& model() const { return *m_model; }
  const Mesh& mesh() const { return *m_mesh; }

 private:
  static DeformationSetup parse(const PyMesh& mesh, const py::object& setup) {
    if (py::isinstance<py::dict>(setup)) {
      return parse_setup_json(json_text(setup, "setup"), "setup", *mesh.mesh, mesh.grid);
    }
    return read_setup_file(setup.cast<std::filesystem::path>(), *mesh.mesh, mesh.grid);
  }
  std::shared_ptr<const Mesh> m_mesh;
  DeformationSetup m_setup;
  std::unique_ptr<DeformationSource> m_model;
  std::mutex m_busy;
};

}  // namespace

void bind_models(py::module_& m) {
  py::class_<PyModel>(m, "Model", "A deformation model of a mesh under a setup (materials, constraints, probe).")
      .def(py::init<const std::string&, const PyMesh&, const py::object&, const std::string&>(), py::arg("name"),
           py::arg("mesh"), py::arg("setup"), py::arg("integration") = "full",
           "`name`: linear, corotational or mass-spring; `setup`: a setup file's path or the same JSON as a dict; "
           "`integration`: full or b-bar (the FEM models).")
      .def("solve", &PyModel::solve, "Solves; returns the report (converged, iterations, residual, seconds, message).")
      .def_property_readonly(
          "displacements",
          [](py::object self) {
            const PyModel& p = self.cast<const PyModel&>();
            return rows_view(p.model().displacements().data()->data(), p.mesh().num_nodes(), 3, self);
          },
          "(n, 3) float64 displacements in mm, a read-only view that the next solve() updates in place")
      .def(
          "deformed_nodes",
          [](const PyModel& p) {
            const std::vector<Vec3> x = p.model().deformed_nodes();
            py::array_t<double> out({x.size(), std::size_t{3}});
            std::copy_n(x.data()->data(), 3 * x.size(), out.mutable_data());
            return out;
          },
          "rest + displacement, a new (n, 3) array")
      .def_property_readonly("name", [](const PyModel& p) { return p.model().name(); });
  m.attr("models") = model_names(kStandaloneDeformationModels);
}

}  // namespace warpslice::python
