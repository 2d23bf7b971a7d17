#include <chrono>

#include <fmt/format.h>

#include "commands.hpp"
#include "image_outputs.hpp"
#include "terminal.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/plane_file.hpp"
#include "warpslice/models/probe_condensation.hpp"
#include "warpslice/scene/demo_phantom.hpp"

namespace warpslice::cli {
namespace {

UnstructuredGrid to_grid(const Mesh& mesh, std::span<const Vec3> displacement) {
  UnstructuredGrid g = to_unstructured_grid(mesh);
  DataArray& u = g.point_data["displacement"];
  u.components = 3;
  for (const Vec3& d : displacement) u.values.insert(u.values.end(), {d.x(), d.y(), d.z()});
  return g;
}

}  // namespace

int run_demo(const DemoArgs& args) {
  std::error_code error;
  std::filesystem::create_directories(args.out, error);
  if (error || !std::filesystem::is_directory(args.out))
    throw IoError(fmt::format("{}: cannot create the output folder: {}", args.out.string(), error.message()));

  const demo::PhantomGeometry geometry;
  notice("demo: meshing the phantom (60 x 90 x 90 mm gel block, 16 mm soft inclusion) with TetGen");
  const Mesh mesh = demo::phantom_mesh(geometry);
  notice(fmt::format("demo: {} nodes, {} tets", mesh.num_nodes(), mesh.num_elements()));
  const double spacing = args.coarse ? 0.5 : 0.25;
  Volume volume;
  {
    Progress progress(fmt::format("demo: synthesizing the B-mode reference volume ({} mm voxels)", spacing));
    volume = demo::phantom_bmode_volume(geometry, spacing, [&](double f) { progress.update(f); });
  }
  write_metaimage(args.out / "reference_volume.mha", volume);

  // The paper's real-time path: linear FEM condensed onto the nodes the probe can touch, once per
  // tilt; each indentation is then a small dense product.
  const MaterialMap materials = demo::phantom_materials(mesh);
  const std::vector<std::int32_t> fixed = demo::bottom_nodes(mesh);
  Slicer slicer(mesh, volume);
  SliceOptions options;
  options.threads = args.threads;
  SliceImage image;
  int frames = 0;
  for (const double tilt : {0.0, 15.0, 30.0, 45.0}) {
    const auto candidates = probe_candidates(mesh, demo::probe_face(geometry, tilt, 0.0), 10.0);
    const auto start = std::chrono::steady_clock::now();
    const ProbeCondensation fem(mesh, materials, fixed, candidates);
    notice(fmt::format("demo: {} deg tilt: linear FEM condensed onto {} probe nodes in {:.0f} ms", tilt,
                       candidates.size(),
                       std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count()));
    for (const double depth : {0.0, 5.0, 10.0}) {
      const ProbeFace probe = demo::probe_face(geometry, tilt, depth);
      std::vector<Vec3> displacement(mesh.num_nodes());
      fem.displacements(probe_contact(mesh, probe), {}, displacement);
      std::vector<Vec3> deformed(mesh.num_nodes());
      for (std::size_t n = 0; n < deformed.size(); ++n) deformed[n] = mesh.rest_nodes()[n] + displacement[n];
      const Probe imaging = demo::probe(geometry, tilt, depth);
      const ImagePlane plane = imaging.image_plane();
      const PixelMask field_of_view = imaging.field_of_view();
      options.field_of_view = &field_of_view;
      const SliceStats stats = slicer.slice(plane, deformed, options, image);
      const std::string stem = fmt::format("tilt{:02.0f}_indent{:02.0f}mm", tilt, depth);
      write_image_file(args.out / (stem + ".png"), plane, image.intensity, display_window(volume));
      write_file_atomically(args.out / (stem + "_plane.json"), plane_to_json(plane));
      if (tilt == 0.0 || tilt == 30.0) write_mesh_file(args.out / (stem + "_mesh.vtu"), to_grid(mesh, displacement));
      fmt::print("wrote {} ({} cut elements, {} inverted)\n", (args.out / (stem + ".png")).string(), stats.cut_elements,
                 stats.inverted_elements);
      ++frames;
    }
  }
  fmt::print(
      "demo: {} frames in {}; reference volume {}; re-slice any of them with\n"
      "  warpslice slice --mesh {}/tilt30_indent10mm_mesh.vtu --volume {}/reference_volume.mha "
      "--plane {}/tilt30_indent10mm_plane.json --out frame.png\n",
      frames, args.out.string(), (args.out / "reference_volume.mha").string(), args.out.string(), args.out.string(),
      args.out.string());
  return 0;
}

}  // namespace warpslice::cli
