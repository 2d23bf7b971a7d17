#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.hpp"
#include "image_outputs.hpp"
#include "terminal.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/output_set.hpp"
#include "warpslice/io/plane_file.hpp"
#include "warpslice/io/volume_file.hpp"
#include "warpslice/modalities/probe_file.hpp"
#include "warpslice/modalities/window_level.hpp"

namespace warpslice::cli {
namespace {

void require_extension(const std::filesystem::path& path, std::initializer_list<const char*> allowed,
                       const char* what) {
  const std::string ext = file_extension(path);
  for (const char* a : allowed)
    if (ext == a) return;
  std::string list;
  for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
  throw InputError(fmt::format("{}: {} must be one of {}", path.string(), what, list));
}

}  // namespace

int run_slice(const SliceArgs& args) {
  // Check every output first, so that no work is wasted and no partial set of files is written.
  if (args.outs.size() != args.volumes.size())
    throw InputError(fmt::format("slice: give one --out per --volume ({} volumes, {} outputs)", args.volumes.size(),
                                 args.outs.size()));
  for (const auto& out : args.outs) require_extension(out, {".mha", ".mhd", ".exr", ".png"}, "the image");
  if (args.window.has_value() != args.level.has_value()) throw InputError("slice: give --window and --level together");
  if (args.window && !args.window_preset.empty())
    throw InputError("slice: give either --window/--level or --window-preset");
  const bool windowed = args.window.has_value() || !args.window_preset.empty();
  if (windowed)
    for (const auto& out : args.outs)
      if (file_extension(out) != ".png")
        throw InputError(
            fmt::format("{}: window/level sets the 8-bit display of .png output; .mha and .exr keep the "
                        "physical values",
                        out.string()));
  if (args.element_ids) require_extension(*args.element_ids, {".mha", ".mhd"}, "the element-id image");
  if (args.rest_points) require_extension(*args.rest_points, {".mha", ".mhd"}, "the rest-point image");
  // All outputs are written together at the end, or none; none may be an input or another output.
  OutputSet outputs;
  outputs.add_input(args.mesh);
  for (const auto& v : args.volumes) outputs.add_input(v);
  if (args.plane) outputs.add_input(*args.plane);
  if (args.probe) outputs.add_input(*args.probe);
  for (const auto& out : args.outs) outputs.claim(out, "image");
  if (args.element_ids) outputs.claim(*args.element_ids, "element-id image");
  if (args.rest_points) outputs.claim(*args.rest_points, "rest-point image");
  if (args.repeat < 1) throw InputError(fmt::format("--repeat must be at least 1, got {}", args.repeat));
  if (args.plane.has_value() == args.probe.has_value())
    throw InputError("slice: give the image geometry with either --plane P.json or --probe P.json");
  if (args.probe_background && !args.probe) throw InputError("slice: --probe-background needs --probe");
  if ((args.slab_mode || args.slab_samples != 0) && args.slab_mm == 0.0)
    throw InputError("slice: --slab-mode and --slab-samples need --slab-mm (the slab's thickness)");

  const UnstructuredGrid grid = read_mesh_file(args.mesh);
  const Mesh mesh = Mesh::from_grid(grid, args.mesh.string());
  if (mesh.num_reoriented() > 0)
    notice(fmt::format("notice: {}: reoriented {} of {} tets that were negatively oriented", args.mesh.string(),
                       mesh.num_reoriented(), mesh.num_elements()));
  const auto displacement = grid.point_data.find(args.displacement_array);
  if (displacement == grid.point_data.end()) {
    std::string names;
    for (const auto& [name, a] : grid.point_data) names += (names.empty() ? "" : ", ") + name;
    throw InputError(fmt::format("{}: no point data array \"{}\" (it has: {}); name another with --displacement-array",
                                 args.mesh.string(), args.displacement_array, names.empty() ? "none" : names));
  }
  const std::vector<Vec3> deformed = deformed_nodes(
      mesh, displacement->second, fmt::format("{}: point data \"{}\"", args.mesh.string(), args.displacement_array));
  std::vector<Volume> volumes;
  for (const auto& path : args.volumes) volumes.push_back(read_volume(path));
  std::optional<Probe> probe;
  if (args.probe) probe = read_probe_file(*args.probe);
  const ImagePlane plane = probe ? probe->image_plane() : read_plane_file(*args.plane);
  const PixelMask field_of_view = probe ? probe->field_of_view() : PixelMask{};

  std::vector<const Volume*> volume_list;
  for (const Volume& v : volumes) volume_list.push_back(&v);
  Slicer slicer(mesh, volume_list);
  SliceOptions options;
  options.interpolation = args.interpolation;
  options.background = args.background;
  options.threads = args.threads;
  options.element_ids = args.element_ids.has_value();
  options.rest_points = args.rest_points.has_value();
  options.quadratic_undeforming = args.quadratic_undeforming;
  options.map_tolerance_mm = args.map_tolerance_mm;  // in range: main's check
  if (probe) {
    options.field_of_view = &field_of_view;
    options.outside_field_value = args.probe_background.value_or(0.0f);
  }
  if (args.slab_mm != 0.0) {
    if (!std::isfinite(args.slab_mm) || args.slab_mm < 0.0)
      throw InputError(
          fmt::format("--slab-mm: the slab thickness must be a finite number >= 0 mm, got {}", args.slab_mm));
    double finest = std::numeric_limits<double>::infinity();
    for (const Volume& v : volumes) finest = std::min(finest, v.geometry().spacing.minCoeff());
    // Odd, so that the middle sample (whose element ids and rest points the slab reports) lies
    // on the plane itself.
    const double needed = std::ceil(args.slab_mm / (0.5 * finest) - 1e-9) + 1.0;
    options.slab.thickness_mm = args.slab_mm;
    options.slab.samples = args.slab_samples != 0 ? args.slab_samples
                           : needed > 4095.0      ? 4095
                                                  : std::max(3, static_cast<int>(needed) | 1);
    options.slab.mode = args.slab_mode ? *value_named(kSlabModeNames, *args.slab_mode) : SlabMode::Mean;  // checked
    try {
      options.slab.validate();
    } catch (const InputError& e) {
      throw InputError(fmt::format("--slab-mm/--slab-samples: {}", e.what()));
    }
  }
  // The display windows, before any work: a bad window must not cost the slicing.
  std::vector<DisplayWindow> windows;
  for (const Volume& v : volumes) {
    DisplayWindow window = display_window(v);
    if (args.window) {
      const WindowLevel wl{*args.window, *args.level};
      wl.validate("--window/--level");
      window = wl.display();
    } else if (args.window_preset == "mr") {
      window = percentile_window(v).display();
    } else if (!args.window_preset.empty()) {
      window = ct_window_preset(args.window_preset).display();
    }
    windows.push_back(window);
  }
  SliceImage image;
  SliceStats stats;
  std::vector<double> milliseconds;
  for (int r = 0; r < args.repeat; ++r) {
    const auto start = std::chrono::steady_clock::now();
    stats = slicer.slice(plane, deformed, options, image);
    milliseconds.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }

  for (std::size_t v = 0; v < volumes.size(); ++v)
    write_image_file(args.outs[v], plane, v == 0 ? image.intensity : image.further_intensities[v - 1], windows[v]);
  if (args.element_ids) write_element_ids(*args.element_ids, image);
  if (args.rest_points) write_rest_points(*args.rest_points, image);
  outputs.commit();

  std::string outs;
  for (const auto& out : args.outs) outs += (outs.empty() ? "" : ", ") + out.string();
  if (options.slab.samples > 1)
    fmt::print("{} mm {} slab of {} samples\n", options.slab.thickness_mm, slab_mode_name(options.slab.mode),
               options.slab.samples);
  fmt::print("wrote {} ({} x {} pixels, {} interpolation): {} cut elements, {} of {} pixels inside the mesh{}\n", outs,
             plane.size[0], plane.size[1], interpolation_name(args.interpolation), stats.cut_elements,
             stats.pixels_inside, probe ? field_of_view.num_pixels() : plane.num_pixels(),
             probe ? fmt::format(" and the {} probe's field of view", probe_type_name(probe->type())) : "");
  if (args.element_ids)
    fmt::print("wrote {} (element id per pixel, -1 outside the mesh, -2 unresolved, -3 outside the field of view)\n",
               args.element_ids->string());
  if (stats.newton_iterations > 0)
    fmt::print(
        "per-pixel undeforming ({}): {:.2f} Newton iterations per pixel (max {}), {} pixels moved to the "
        "element that holds them\n",
        describe_elements(mesh),
        double(stats.newton_iterations) / double(std::max<std::int64_t>(stats.pixels_inside, 1)),
        stats.max_newton_iterations, stats.reassigned_pixels);
  if (stats.unresolved_pixels > 0)
    notice(
        fmt::format("warning: {} pixels could not be mapped back to the rest state (background; element id -2; "
                    "first pixel indices: {})",
                    stats.unresolved_pixels, fmt::join(stats.first_unresolved, ", ")));
  if (args.rest_points)
    fmt::print("wrote {} (rest position per pixel in mm, NaN outside)\n", args.rest_points->string());
  if (stats.inverted_elements > 0)
    notice(
        fmt::format("warning: {} cut elements are inverted by the deformation (first: {}); pixels in them map "
                    "through a folded element",
                    stats.inverted_elements, fmt::join(stats.first_inverted, ", ")));
  if (args.repeat > 1) {
    std::nth_element(milliseconds.begin(), milliseconds.begin() + milliseconds.size() / 2, milliseconds.end());
    fmt::print("median {:.3f} ms per frame over {} frames (file I/O excluded)\n", milliseconds[milliseconds.size() / 2],
               args.repeat);
  }
  return 0;
}

}  // namespace warpslice::cli
