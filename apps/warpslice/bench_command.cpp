// warpslice bench: slicer time against the floor (a plain affine reslice of the undeformed
// volume on the same plane), against pixel count, cut-element count and uncut mesh size.
#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "demo_scene.hpp"
#include "terminal.hpp"
#include "warpslice/core/parallel.hpp"
#include "warpslice/core/slicer.hpp"

namespace warpslice::cli {
namespace {

using nlohmann::json;

template <class F>
double median_ms(int frames, F&& f) {
  for (int w = 0; w < 3; ++w) f();
  std::vector<double> ms;
  for (int k = 0; k < frames; ++k) {
    const auto start = std::chrono::steady_clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

std::vector<Vec3> indented(const Mesh& mesh, const IndentationParameters& probe) {
  return indentation_field(mesh, probe).deformed_nodes();
}

// The phantom plus a structured block of `cubes`^3 x 6 tets far to the side: many more elements,
// none of them cut by the probe's plane.
Mesh with_far_block(const Mesh& phantom, int cubes) {
  const Mesh block = structured_tet_mesh({cubes, cubes, cubes}, Vec3::Constant(60.0 / cubes), Vec3(200.0, 0.0, 0.0));
  std::vector<Vec3> nodes(phantom.rest_nodes().begin(), phantom.rest_nodes().end());
  std::vector<Mesh::Tet> tets(phantom.tets().begin(), phantom.tets().end());
  const auto base = static_cast<std::int32_t>(nodes.size());
  nodes.insert(nodes.end(), block.rest_nodes().begin(), block.rest_nodes().end());
  for (Mesh::Tet t : block.tets()) tets.push_back({t[0] + base, t[1] + base, t[2] + base, t[3] + base});
  return Mesh(std::move(nodes), std::move(tets), "benchmark mesh");
}

}  // namespace

int run_bench(const BenchArgs& args) {
  const int frames = args.quick ? 5 : args.frames;
  const int all = resolve_thread_count(0);
  const demo::PhantomGeometry geometry;
  const IndentationParameters probe = demo::probe_indentation(geometry, 30.0, 5.0);
  const ImagePlane plane = demo::probe(geometry, 30.0, 5.0).image_plane();
  notice("bench: building the demo scene");
  const Mesh mesh = demo::phantom_mesh(geometry);
  const Volume volume = demo::phantom_bmode_volume(geometry, args.quick ? 0.5 : 0.25);
  const std::vector<Vec3> deformed = indented(mesh, probe);
  json report;
  report["scene"] = {{"nodes", mesh.num_nodes()}, {"tets", mesh.num_elements()},
                     {"image", {plane.size[0], plane.size[1]}}, {"probe_tilt_deg", 30}, {"indentation_mm", 5},
                     {"volume_voxels", volume.geometry().num_voxels()}, {"threads_all", all}, {"frames", frames}};

  Slicer slicer(mesh, volume);
  SliceImage image;
  // 1. Slicer against the floor, per interpolation and thread count.
  {
    Progress progress("bench: slicer against the affine-reslice floor");
    int done = 0;
    for (const auto interp : {Interpolation::Nearest, Interpolation::Linear})
      for (const int threads : {1, all}) {
        SliceOptions o;
        o.interpolation = interp;
        o.threads = threads;
        const double slicer_ms = median_ms(frames, [&] { slicer.slice(plane, deformed, o, image); });
        const double cut_ms = median_ms(frames, [&] { slicer.cut(plane, deformed); });
        const double floor_ms = median_ms(frames, [&] { affine_reslice(volume, plane, o, image); });
        report["frame"].push_back({{"interpolation", interpolation_name(interp)}, {"threads", threads},
                                   {"cut_elements", slicer.stats().cut_elements}, {"slicer_ms", slicer_ms},
                                   {"section_rows", slicer.stats().section_rows}, {"cut_ms", cut_ms}, {"floor_ms", floor_ms}, {"ratio", slicer_ms / floor_ms}});
        progress.update(++done / 4.0);
      }
  }
  // 2. Time against pixel count at a fixed physical span.
  SliceOptions linear;
  linear.threads = 1;
  {
    Progress progress("bench: time against pixel count");
    const double fractions[] = {0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0};
    int done = 0;
    for (const double f : fractions) {
      ImagePlane p = plane;
      const double s = std::sqrt(f);
      p.size = {std::max<std::int64_t>(1, std::llround(220 * s)), std::max<std::int64_t>(1, std::llround(410 * s))};
      p.spacing = {plane.spacing[0] * double(plane.size[0] - 1) / double(p.size[0] - 1),
                   plane.spacing[1] * double(plane.size[1] - 1) / double(p.size[1] - 1)};
      const double slicer_ms = median_ms(frames, [&] { slicer.slice(p, deformed, linear, image); });
      const double floor_ms = median_ms(frames, [&] { affine_reslice(volume, p, linear, image); });
      report["pixels"].push_back({{"fraction", f}, {"pixels", p.num_pixels()}, {"slicer_ms", slicer_ms},
                                  {"floor_ms", floor_ms}, {"ns_per_pixel", 1e6 * slicer_ms / double(p.num_pixels())}});
      progress.update(++done / double(std::size(fractions)));
    }
  }
  // 3. Time against cut-element count at fixed pixels: the same scene meshed ever finer.
  {
    Progress progress("bench: time against cut-element count (remeshing)");
    const double volumes[] = {1500.0, 400.0, 100.0, 25.0};
    int done = 0;
    for (const double v : (args.quick ? std::vector<double>{1500.0, 400.0} : std::vector<double>(std::begin(volumes), std::end(volumes)))) {
      const Mesh fine = demo::phantom_mesh(geometry, v);
      const std::vector<Vec3> x = indented(fine, probe);
      Slicer s(fine, volume);
      const double slicer_ms = median_ms(frames, [&] { s.slice(plane, x, linear, image); });
      const double floor_ms = median_ms(frames, [&] { affine_reslice(volume, plane, linear, image); });
      report["cut_elements"].push_back({{"tets", fine.num_elements()}, {"cut_elements", s.stats().cut_elements},
                                        {"slicer_ms", slicer_ms}, {"floor_ms", floor_ms}});
      progress.update(++done / (args.quick ? 2.0 : 4.0));
    }
  }
  // 4. Elements the plane does not cut must cost nothing per frame.
  {
    Progress progress("bench: time against uncut mesh size");
    const int cubes = args.quick ? 12 : 33;
    const Mesh big = with_far_block(mesh, cubes);
    const std::vector<Vec3> x = indented(big, probe);
    Slicer s(big, volume);
    const double base_ms = median_ms(frames, [&] { slicer.slice(plane, deformed, linear, image); });
    progress.update(0.5);
    const double big_ms = median_ms(frames, [&] { s.slice(plane, x, linear, image); });
    report["uncut_elements"] = {{"small_tets", mesh.num_elements()}, {"large_tets", big.num_elements()},
                                {"small_boundary_faces", mesh.boundary_faces().size()},
                                {"large_boundary_faces", big.boundary_faces().size()},
                                {"cut_elements", s.stats().cut_elements}, {"small_ms", base_ms}, {"large_ms", big_ms},
                                {"growth", big_ms / base_ms}};
  }

  // 5. Element types at equal pixels and similar element counts: the phantom's block meshed with
  // structured linear tets, the same as 10-node tets (corner rule, and quadratic undeforming),
  // and hexahedra; the probe pressing 5 mm (mild) and 20 mm (strong distortion under it).
  {
    Progress progress("bench: element types");
    const Mesh tets = structured_tet_mesh({7, 10, 10}, Vec3(60.0 / 7, 9.0, 9.0), Vec3::Zero());
    const Mesh quadratic = quadratic_tet_mesh(tets);
    const Mesh hexes = structured_hex_mesh({12, 18, 18}, Vec3::Constant(5.0), Vec3::Zero());
    struct Case {
      std::string name;
      const Mesh* mesh;
      bool quadratic_undeforming;
    };
    const Case cases[] = {{"linear tets", &tets, false}, {"10-node tets, corner rule", &quadratic, false},
                          {"10-node tets, quadratic undeforming", &quadratic, true}, {"hexahedra", &hexes, false}};
    int done = 0;
    for (const double depth : {5.0, 20.0}) {
      const IndentationParameters press = demo::probe_indentation(geometry, 30.0, depth);
      const ImagePlane p = demo::probe(geometry, 30.0, depth).image_plane();
      for (const Case& c : cases) {
        const std::vector<Vec3> x = indented(*c.mesh, press);
        Slicer s(*c.mesh, volume);
        SliceOptions o = linear;
        o.quadratic_undeforming = c.quadratic_undeforming;
        const double slicer_ms = median_ms(frames, [&] { s.slice(p, x, o, image); });
        const double floor_ms = median_ms(frames, [&] { affine_reslice(volume, p, o, image); });
        const SliceStats st = s.stats();
        // The corner rule's error against quadratic undeforming: rest positions of the pixels
        // both map, in mm.
        double gap_mean = 0.0, gap_max = 0.0;
        if (c.quadratic_undeforming) {
          SliceOptions corner = o, curved = o;
          corner.quadratic_undeforming = false;
          corner.rest_points = curved.rest_points = true;
          SliceImage a, b;
          s.slice(p, x, corner, a);
          s.slice(p, x, curved, b);
          std::int64_t both = 0;
          for (std::size_t k = 0; 3 * k < a.rest_points.size(); ++k) {
            const Vec3 pa = Eigen::Map<const Vec3>(&a.rest_points[3 * k]), pb = Eigen::Map<const Vec3>(&b.rest_points[3 * k]);
            if (!pa.allFinite() || !pb.allFinite()) continue;
            const double d = (pa - pb).norm();
            gap_mean += d, gap_max = std::max(gap_max, d), ++both;
          }
          gap_mean /= double(std::max<std::int64_t>(both, 1));
        }
        report["element_types"].push_back(
            {{"elements", c.name}, {"indentation_mm", depth}, {"count", c.mesh->num_elements()},
             {"cut_elements", st.cut_elements}, {"slicer_ms", slicer_ms}, {"floor_ms", floor_ms},
             {"pixels_inside", st.pixels_inside},
             {"newton_per_pixel", double(st.newton_iterations) / double(std::max<std::int64_t>(st.pixels_inside, 1))},
             {"newton_max", st.max_newton_iterations}, {"reassigned", st.reassigned_pixels},
             {"unresolved", st.unresolved_pixels}, {"corner_rule_gap_mean_mm", gap_mean},
             {"corner_rule_gap_max_mm", gap_max}});
        progress.update(++done / 8.0);
      }
    }
  }

  if (args.json) {
    fmt::print("{}\n", report.dump(2));
    return 0;
  }
  const json& sc = report["scene"];
  fmt::print("scene: {} nodes, {} tets; image {} x {}; probe tilt 30 deg, 5 mm indentation; {} frames per median; "
             "{} threads = all\n\n",
             sc["nodes"].get<int>(), sc["tets"].get<int>(), plane.size[0], plane.size[1], frames, all);
  fmt::print("| interpolation | threads | cut elements | slicer ms | of which cut ms | floor ms | slicer / floor |\n"
             "|---|---|---|---|---|---|---|\n");
  for (const json& r : report["frame"])
    fmt::print("| {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.2f} |\n", r["interpolation"].get<std::string>(),
               r["threads"].get<int>(), r["cut_elements"].get<int>(), r["slicer_ms"].get<double>(),
               r["cut_ms"].get<double>(), r["floor_ms"].get<double>(), r["ratio"].get<double>());
  fmt::print("\n| pixels (fraction) | slicer ms | floor ms | ns per pixel |\n|---|---|---|---|\n");
  for (const json& r : report["pixels"])
    fmt::print("| {} ({:.0f} %) | {:.3f} | {:.3f} | {:.1f} |\n", r["pixels"].get<std::int64_t>(), 100 * r["fraction"].get<double>(),
               r["slicer_ms"].get<double>(), r["floor_ms"].get<double>(), r["ns_per_pixel"].get<double>());
  fmt::print("\n| mesh tets | cut elements | slicer ms | floor ms |\n|---|---|---|---|\n");
  for (const json& r : report["cut_elements"])
    fmt::print("| {} | {} | {:.3f} | {:.3f} |\n", r["tets"].get<int>(), r["cut_elements"].get<int>(),
               r["slicer_ms"].get<double>(), r["floor_ms"].get<double>());
  const json& u = report["uncut_elements"];
  fmt::print("\n| mesh | tets | boundary faces | slicer ms |\n|---|---|---|---|\n| phantom | {} | {} | {:.3f} |\n"
             "| phantom + far block | {} | {} | {:.3f} |\n\ngrowth: {:.3f}x\n",
             u["small_tets"].get<int>(), u["small_boundary_faces"].get<int>(), u["small_ms"].get<double>(),
             u["large_tets"].get<int>(), u["large_boundary_faces"].get<int>(), u["large_ms"].get<double>(),
             u["growth"].get<double>());
  fmt::print("\n| elements | indentation mm | count | cut | slicer ms | floor ms | pixels inside | Newton per pixel (max) | "
             "moved | unresolved | corner rule off by (mean / max mm) |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const json& r : report["element_types"])
    fmt::print("| {} | {} | {} | {} | {:.3f} | {:.3f} | {} | {:.2f} ({}) | {} | {} | {} |\n", r["elements"].get<std::string>(),
               r["indentation_mm"].get<double>(), r["count"].get<int>(), r["cut_elements"].get<int>(),
               r["slicer_ms"].get<double>(), r["floor_ms"].get<double>(), r["pixels_inside"].get<std::int64_t>(),
               r["newton_per_pixel"].get<double>(), r["newton_max"].get<int>(), r["reassigned"].get<std::int64_t>(),
               r["unresolved"].get<std::int64_t>(),
               r["corner_rule_gap_max_mm"].get<double>() > 0
                   ? fmt::format("{:.4f} / {:.4f}", r["corner_rule_gap_mean_mm"].get<double>(), r["corner_rule_gap_max_mm"].get<double>())
                   : std::string("-"));
  return 0;
}

}  // namespace warpslice::cli
