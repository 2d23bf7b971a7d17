#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "commands.hpp"
#include "terminal.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/output_set.hpp"
#include "warpslice/modalities/probe_file.hpp"
#include "warpslice/models/model_factory.hpp"
#include "warpslice/models/setup_file.hpp"

namespace warpslice::cli {

int run_deform(const DeformArgs& args) {
  const std::string ext = file_extension(args.out);
  if (ext != ".vtu" && ext != ".vtk" && ext != ".msh")
    throw InputError(fmt::format("{}: the output mesh must be .vtu, .vtk or .msh", args.out.string()));
  OutputSet outputs;
  outputs.add_input(args.mesh);
  outputs.add_input(args.setup);
  if (args.probe) outputs.add_input(*args.probe);
  outputs.claim(args.out, "output mesh");
  UnstructuredGrid grid = read_mesh_file(args.mesh);
  const Mesh mesh = Mesh::from_grid(grid, args.mesh.string());
  std::vector<bool> used(mesh.num_nodes(), false);
  for (std::int32_t n : mesh.connectivity()) used[n] = true;
  if (const auto unused = std::count(used.begin(), used.end(), false); unused > 0)
    throw InputError(
        fmt::format("{}: {} points belong to no element; the deformation models need every point in "
                    "an element (nothing would hold it)",
                    args.mesh.string(), unused));
  DeformationSetup setup = read_setup_file(args.setup, mesh, grid);
  if (args.probe) {
    if (setup.probe)
      throw InputError(fmt::format("{}: has a \"probe\" and --probe {} is given too: use one", args.setup.string(),
                                   args.probe->string()));
    if (!std::isfinite(args.indentation) || args.indentation < 0.0)
      throw InputError(fmt::format("--indentation must be a finite number >= 0 mm, got {}", args.indentation));
    const ProbeFace face = read_probe_file(*args.probe).contact_face(args.indentation);
    const auto contact = probe_contact(mesh, face);
    if (contact.empty() && args.indentation > 0.0)
      throw InputError(fmt::format("{}: the probe's face touches no boundary node of {} at {} mm indentation",
                                   args.probe->string(), args.mesh.string(), args.indentation));
    setup.conditions.prescribed.insert(setup.conditions.prescribed.end(), contact.begin(), contact.end());
    setup.conditions.validate(mesh.num_nodes(), args.probe->string());
    setup.probe = face;
  } else if (args.indentation != 0.0) {
    throw InputError("--indentation needs --probe");
  }
  auto model = make_deformation_model(args.model, mesh, setup.materials, args.integration);
  model->set_boundary_conditions(setup.conditions);
  const SolveReport report = model->solve();
  fmt::print("{}: {} nodes, {} {}; {:.3f} ms, {} iterations, residual {:.3g}{}{}\n", model->name(), mesh.num_nodes(),
             mesh.num_elements(), describe_elements(mesh), 1e3 * report.seconds, report.iterations, report.residual,
             report.message.empty() ? "" : "; ", report.message);
  if (!report.converged)
    throw InputError(
        fmt::format("{} model did not converge on {}: {}", model->name(), args.setup.string(), report.message));
  // Points are the rest nodes as read; reoriented tets change no node, so the array lines up.
  for (std::size_t n = 0; n < model->displacements().size(); ++n)
    if (!model->displacements()[n].allFinite())
      throw InputError(
          fmt::format("{} model on {}: the displacement of node {} is not finite (forces or prescribed "
                      "displacements too large for the model); nothing written",
                      model->name(), args.setup.string(), n));
  // A finite but absurd answer (a force of 1e300 mN) is as wrong as an infinite one.
  Vec3 lo = mesh.rest_nodes()[0], hi = lo;
  for (const Vec3& p : mesh.rest_nodes()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double size = (hi - lo).norm();
  for (std::size_t n = 0; n < model->displacements().size(); ++n)
    if (model->displacements()[n].norm() > 100.0 * size)
      throw InputError(
          fmt::format("{} model on {}: node {} moves {:.3g} mm, more than 100 times the mesh's size ({:.3g} "
                      "mm): the loads are not physical; nothing written",
                      model->name(), args.setup.string(), n, model->displacements()[n].norm(), size));
  DataArray& u = grid.point_data["displacement"];
  u.components = 3;
  u.values.clear();
  for (const Vec3& d : model->displacements()) u.values.insert(u.values.end(), {d.x(), d.y(), d.z()});
  write_mesh_file(args.out, grid);
  outputs.commit();
  double largest = 0.0;
  for (const Vec3& d : model->displacements()) largest = std::max(largest, d.norm());
  fmt::print("wrote {} (point data \"displacement\", largest {:.3f} mm)\n", args.out.string(), largest);
  return 0;
}

}  // namespace warpslice::cli
