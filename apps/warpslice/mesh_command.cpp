// warpslice mesh: structured boxes (hexahedra, wedges, pyramids, linear or 10-node tets, a mix), hexahedra from a
// labelled voxel volume, and closed surfaces (STL, OBJ, OFF, PLY) or the demo phantom through
// TetGen.
#include <fmt/format.h>

#include "commands.hpp"
#include "terminal.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/memory_budget.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/output_set.hpp"
#include "warpslice/io/volume_file.hpp"
#include "warpslice/meshing/structured_mesh.hpp"
#include "warpslice/meshing/surface_file.hpp"
#include "warpslice/meshing/voxel_mesh.hpp"
#include "warpslice/scene/demo_phantom.hpp"
#include "warpslice/tetgen/tetrahedralize.hpp"

namespace warpslice::cli {

int run_mesh(const MeshArgs& args) {
  const int sources =
      int(args.box.has_value()) + int(args.labels.has_value()) + int(args.surface.has_value()) + int(args.phantom);
  if (sources != 1) throw InputError("mesh: give exactly one of --box, --labels, --surface and --phantom");
  const bool tetrahedralized = args.surface || args.phantom;
  const std::string elements = !args.elements.empty() ? args.elements : tetrahedralized ? "tet" : "hex";
  if (elements != "hex" && elements != "wedge" && elements != "pyramid" && elements != "mixed" && elements != "tet" &&
      elements != "tet10")
    throw InputError(fmt::format("mesh: --elements {}: use hex, wedge, pyramid, mixed, tet or tet10", elements));
  if ((elements == "wedge" || elements == "pyramid" || elements == "mixed") && !args.box)
    throw InputError(fmt::format("mesh: --elements {} splits the cells of a --box", elements));
  OutputSet outputs;
  if (args.labels) outputs.add_input(*args.labels);
  if (args.surface) outputs.add_input(*args.surface);
  outputs.claim(args.out, "output mesh");
  const std::string out_ext = file_extension(args.out);
  if (out_ext != ".vtu" && out_ext != ".vtk" && out_ext != ".msh")
    throw InputError(fmt::format("{}: meshes are written as .vtu, .vtk or .msh", args.out.string()));
  if (!(args.max_volume >= 0.0) || !std::isfinite(args.max_volume) || !(args.quality >= 1.0) ||
      !std::isfinite(args.quality))
    throw InputError(
        fmt::format("mesh: --max-volume must be a finite number >= 0 and --quality a finite number >= 1, "
                    "got {} and {}",
                    args.max_volume, args.quality));
  Mesh mesh = [&] {
    if (args.box) {
      const auto& box = *args.box;
      const auto& cells = args.cells;
      if (!(box[0] > 0 && box[1] > 0 && box[2] > 0))
        throw InputError(fmt::format("mesh: --box {} {} {}: sizes must be positive (mm)", box[0], box[1], box[2]));
      // The whole mesh, its grid copy and the file's text are in memory at once: check before building.
      const double n_cells = double(cells[0]) * cells[1] * cells[2];
      const double n_nodes =
          double(cells[0] + 1) * (cells[1] + 1) * (cells[2] + 1) * (elements == "tet10" ? 8.0 : 1.0) +
          (elements == "pyramid" || elements == "mixed" ? n_cells : 0.0);
      const double n_elements = n_cells * (elements == "hex" ? 1.0 : elements == "wedge" ? 2.0 : 6.0);
      const double per_element = elements == "hex" || elements == "mixed" ? 8.0
                                 : elements == "wedge"                    ? 6.0
                                 : elements == "pyramid"                  ? 5.0
                                 : elements == "tet"                      ? 4.0
                                                                          : 10.0;
      if (n_nodes > 2e9 || n_elements * per_element > 2e9)
        throw InputError(
            fmt::format("mesh: --cells {} {} {} ({} {:.3g} elements, {:.3g} nodes) is beyond the 2e9 "
                        "node and connectivity entries a mesh can index",
                        cells[0], cells[1], cells[2], elements, n_elements, n_nodes));
      require_memory(n_elements * (per_element * 24.0 + 40.0) + n_nodes * 100.0,
                     fmt::format("mesh: --cells {} {} {} ({:.3g} {} elements, {:.3g} nodes)", cells[0], cells[1],
                                 cells[2], n_elements, elements, n_nodes));
      const Vec3 cell(box[0] / cells[0], box[1] / cells[1], box[2] / cells[2]);
      const Vec3 origin(args.origin[0], args.origin[1], args.origin[2]);
      if (!origin.allFinite()) throw InputError("mesh: --origin must be finite (mm)");
      if (elements == "hex") return structured_hex_mesh(cells, cell, origin);
      if (elements == "wedge") return wedge_mesh(structured_hex_mesh(cells, cell, origin));
      if (elements == "pyramid") return pyramid_mesh(structured_hex_mesh(cells, cell, origin));
      if (elements == "mixed") return mixed_box_mesh(cells, cell, origin);
      const Mesh tets = structured_tet_mesh(cells, cell, origin);
      return elements == "tet10" ? quadratic_tet_mesh(tets) : tets;
    }
    if (args.labels) {
      if (elements != "hex") throw InputError("mesh: --labels makes hexahedra; --elements must be hex");
      const Volume labels = read_volume(*args.labels);
      VoxelMeshOptions options;
      options.block = args.block;
      options.labels = args.keep_labels;
      options.background = args.background;
      Progress progress("mesh: voxels to hexahedra");
      return hex_mesh_from_labels(labels, options, args.labels->string(), [&](double f) { progress.update(f); });
    }
    if (elements == "hex")
      throw InputError("mesh: --surface and --phantom are tetrahedralized; --elements must be tet or tet10");
    const bool quadratic = elements == "tet10";
    if (args.surface) {
      const TriangleSurface surface = read_surface_file(*args.surface);
      TetgenOptions options;
      options.max_volume = args.max_volume;
      options.max_radius_edge_ratio = args.quality;
      options.quadratic = quadratic;
      ElapsedTime elapsed("mesh: TetGen");
      options.waiting = [&](double seconds) { elapsed.update(seconds); };
      notice(
          fmt::format("mesh: tetrahedralizing {} ({} points, {} triangles, {:.6g} mm^3 inside; TetGen, max volume {} "
                      "mm^3, radius-edge ratio {}{})",
                      args.surface->string(), surface.points.size(), surface.triangles.size(),
                      std::abs(enclosed_volume(surface)), args.max_volume, args.quality, quadratic ? ", -o2" : ""));
      return tetrahedralize(surface, options);
    }
    notice(fmt::format("mesh: tetrahedralizing the demo phantom (TetGen, max volume {} mm^3, radius-edge ratio {}{})",
                       args.max_volume, args.quality, quadratic ? ", -o2" : ""));
    return demo::phantom_mesh(demo::PhantomGeometry{}, args.max_volume, args.quality, quadratic);
  }();
  write_mesh_file(args.out, to_unstructured_grid(mesh));
  outputs.commit();
  std::size_t labelled = 0;
  for (std::int32_t l : mesh.labels()) labelled += l != 0;
  fmt::print("wrote {}: {} nodes, {} {}{}\n", args.out.string(), mesh.num_nodes(), mesh.num_elements(),
             describe_elements(mesh),
             mesh.labels().empty() ? "" : fmt::format(", cell data material_id ({} labelled)", labelled));
  return 0;
}

}  // namespace warpslice::cli
