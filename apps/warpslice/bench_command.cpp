// warpslice bench: slicer time against the floor (a plain affine reslice of the undeformed
// volume on the same plane), against pixel count, cut-element count and uncut mesh size.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iterator>
#include <limits>
#include <numbers>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bench_ultrasound.hpp"
#include "commands.hpp"
#include "terminal.hpp"
#include "warpslice/core/parallel.hpp"
#include "warpslice/core/sampling.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/elements/element_registry.hpp"
#include "warpslice/meshing/structured_mesh.hpp"
#include "warpslice/scene/demo_phantom.hpp"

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

// Medians of two workloads timed in alternation, frame by frame, so that a shared machine's
// changes of speed fall on both alike and their ratio stays meaningful.
template <class A, class B>
std::pair<double, double> alternating_medians(int frames, A&& a, B&& b) {
  for (int w = 0; w < 3; ++w) a(), b();
  std::vector<double> ta, tb;
  const auto time = [](auto&& f) {
    const auto start = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  };
  for (int k = 0; k < frames; ++k) ta.push_back(time(a)), tb.push_back(time(b));
  std::nth_element(ta.begin(), ta.begin() + ta.size() / 2, ta.end());
  std::nth_element(tb.begin(), tb.begin() + tb.size() / 2, tb.end());
  return {ta[ta.size() / 2], tb[tb.size() / 2]};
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

// The demo volume's voxels as another type (values kept; int16 and float as CT and MR volumes come).
template <class Voxel>
Volume converted(const Volume& volume) {
  const auto& bytes = std::get<std::vector<std::uint8_t>>(volume.voxels());
  return Volume(volume.geometry(), std::vector<Voxel>(bytes.begin(), bytes.end()), "benchmark volume");
}

// Speed at scale: a 1024 x 1024 image through a structured tet mesh of the phantom's box
// (34 x 50 x 50 cubes, 510 000 tets; 14 000 of them cut), indented as the demo, on one thread
// and on all; each slicer frame alternates with its floor, and the cut alone is timed beside.
json bench_scale(int frames, bool quick, const demo::PhantomGeometry& geometry, const Volume& volume,
                 const IndentationParameters& probe, ImagePlane plane, const std::function<void(double)>& progress) {
  const std::array<int, 3> cubes = quick ? std::array<int, 3>{12, 18, 18} : std::array<int, 3>{34, 50, 50};
  const std::int64_t side = quick ? 256 : 1024;
  const Mesh mesh =
      structured_tet_mesh(cubes, geometry.size.cwiseQuotient(Vec3(cubes[0], cubes[1], cubes[2])), Vec3::Zero());
  const std::vector<Vec3> deformed = indented(mesh, probe);
  plane.spacing = {plane.spacing[0] * double(plane.size[0] - 1) / double(side - 1),
                   plane.spacing[1] * double(plane.size[1] - 1) / double(side - 1)};
  plane.size = {side, side};
  Slicer slicer(mesh, volume);
  SliceImage image;
  json rows = json::array();
  const int all = resolve_thread_count(0);
  int done = 0;
  for (const int threads : {1, all}) {
    SliceOptions o;
    o.threads = threads;
    const auto [slicer_ms, floor_ms] = alternating_medians(
        frames, [&] { slicer.slice(plane, deformed, o, image); }, [&] { affine_reslice(volume, plane, o, image); });
    const std::int64_t inside = slicer.stats().pixels_inside;
    const double cut_ms = median_ms(frames, [&] { slicer.cut(plane, deformed, threads); });
    const std::int64_t cut = slicer.stats().cut_elements;
    rows.push_back({{"threads", threads},
                    {"tets", mesh.num_elements()},
                    {"image", {side, side}},
                    {"cut_elements", cut},
                    {"section_rows", slicer.stats().section_rows},
                    {"pixels_inside", inside},
                    {"slicer_ms", slicer_ms},
                    {"cut_ms", cut_ms},
                    {"floor_ms", floor_ms},
                    {"ratio", slicer_ms / floor_ms},
                    {"us_per_cut_element", 1e3 * cut_ms / double(std::max<std::int64_t>(1, cut))},
                    {"ns_per_pixel", 1e6 * slicer_ms / double(plane.num_pixels())}});
    progress(++done / 2.0);
    if (all == 1) break;
  }
  return rows;
}

const char* scale_progress_label(bool quick) {
  return quick ? "bench: a 256 x 256 image through 23 328 tets" : "bench: a 1024 x 1024 image through 510 000 tets";
}

void print_scale(const json& rows) {
  fmt::print(
      "\n| image | tets | cut elements | threads | slicer ms | of which cut ms | µs per cut element | floor ms | "
      "slicer / floor |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (const json& r : rows)
    fmt::print("| {} x {} | {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.2f} |\n", r["image"][0].get<int>(),
               r["image"][1].get<int>(), r["tets"].get<int>(), r["cut_elements"].get<int>(), r["threads"].get<int>(),
               r["slicer_ms"].get<double>(), r["cut_ms"].get<double>(), r["us_per_cut_element"].get<double>(),
               r["floor_ms"].get<double>(), r["ratio"].get<double>());
}

// The span kernels (SIMD where the CPU has it) against the plain scalar loop, in alternation,
// on the floor (affine_reslice) and in the slicer; one thread, so that it is the kernel that is timed.
json bench_span_kernels(int frames, const Volume& volume, const Mesh& mesh, std::span<const Vec3> deformed,
                        const ImagePlane& plane) {
  json rows = json::array();
  // Best against Scalar whatever WARPSLICE_SPAN_KERNEL chose; that choice is back afterwards.
  const SpanKernel chosen = span_kernel();
  const auto best_and_scalar = [&](auto&& f) {
    const auto with = [&](SpanKernel kernel) {
      set_span_kernel(kernel);
      f();
    };
    const auto medians = alternating_medians(
        frames, [&] { with(SpanKernel::Best); }, [&] { with(SpanKernel::Scalar); });
    set_span_kernel(chosen);
    return medians;
  };
  const Volume int16 = converted<std::int16_t>(volume), floats = converted<float>(volume);
  const std::pair<const char*, const Volume*> volumes[] = {{"uint8", &volume}, {"int16", &int16}, {"float", &floats}};
  const double pixels = static_cast<double>(plane.num_pixels());
  SliceImage image;
  Slicer slicer(mesh, volume);
  for (const auto& typed : volumes)
    for (const auto interp : {Interpolation::Nearest, Interpolation::Linear}) {
      // Not a structured binding: clang 14 (the ThreadSanitizer build) cannot capture one.
      const char* type = typed.first;
      const Volume* v = typed.second;
      SliceOptions o;
      o.interpolation = interp;
      o.threads = 1;
      const auto [best_ms, scalar_ms] = best_and_scalar([&] { affine_reslice(*v, plane, o, image); });
      json row{{"voxels", type},
               {"interpolation", interpolation_name(interp)},
               {"kernel", best_span_kernel_name()},
               {"floor_ms", best_ms},
               {"scalar_floor_ms", scalar_ms},
               {"ns_per_pixel", 1e6 * best_ms / pixels},
               {"scalar_ns_per_pixel", 1e6 * scalar_ms / pixels},
               {"speedup", scalar_ms / best_ms}};
      if (v == &volume) {
        const auto [slicer_ms, scalar_slicer_ms] = best_and_scalar([&] { slicer.slice(plane, deformed, o, image); });
        row["slicer_ms"] = slicer_ms;
        row["scalar_slicer_ms"] = scalar_slicer_ms;
      }
      rows.push_back(row);
    }
  return rows;
}

void print_span_kernels(const json& rows) {
  fmt::print(
      "\n| voxels | interpolation | kernel | floor ms | scalar floor ms | ns per pixel (scalar) | speed-up | slicer ms "
      "(scalar) |\n|---|---|---|---|---|---|---|---|\n");
  for (const json& r : rows)
    fmt::print("| {} | {} | {} | {:.3f} | {:.3f} | {:.2f} ({:.2f}) | {:.2f} | {} |\n", r["voxels"].get<std::string>(),
               r["interpolation"].get<std::string>(), r["kernel"].get<std::string>(), r["floor_ms"].get<double>(),
               r["scalar_floor_ms"].get<double>(), r["ns_per_pixel"].get<double>(),
               r["scalar_ns_per_pixel"].get<double>(), r["speedup"].get<double>(),
               r.contains("slicer_ms")
                   ? fmt::format("{:.3f} ({:.3f})", r["slicer_ms"].get<double>(), r["scalar_slicer_ms"].get<double>())
                   : std::string("-"));
}

// Element types at equal pixels and similar element counts: the phantom's block meshed with
// structured linear tets, the same as 10-node tets (corner rule, and quadratic undeforming),
// hexahedra, those split into wedges and into pyramids, and a mix (thirds of hexahedra, pyramids with tets on the
// boundary, wedges); the probe pressing 5 mm (mild) and 20 mm (strong distortion
// under it). The curved ones at each map tolerance too, against the tightest: speed against error.
json bench_element_types(int frames, const demo::PhantomGeometry& geometry, const Volume& volume,
                         const std::function<void(double)>& progress) {
  json rows;
  SliceImage image;
  SliceOptions linear;
  linear.threads = 1;
  const Mesh tets = structured_tet_mesh({7, 10, 10}, Vec3(60.0 / 7, 9.0, 9.0), Vec3::Zero());
  const Mesh quadratic = quadratic_tet_mesh(tets);
  const Mesh hexes = structured_hex_mesh({12, 18, 18}, Vec3::Constant(5.0), Vec3::Zero());
  // The same hexahedra as an engineering mesh has them: every node, boundary ones too, moved by up
  // to 0.75 mm and by a gentle swirl about the long axis, so faces curve and planes cut some
  // cells in patterns no convex cell has.
  const Mesh distorted_hexes = [&] {
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> shift(-0.75, 0.75);
    std::vector<Vec3> nodes(hexes.rest_nodes().begin(), hexes.rest_nodes().end());
    const Vec3 centre(30.0, 45.0, 45.0);
    for (Vec3& n : nodes) {
      const Vec3 d = n - centre;
      const double angle = 0.05 * std::sin(std::numbers::pi * d.x() / 30.0);
      const double c = std::cos(angle), s = std::sin(angle);
      n = centre + Vec3(d.x(), c * d.y() - s * d.z(), s * d.y() + c * d.z()) + Vec3(shift(rng), shift(rng), shift(rng));
    }
    return Mesh(std::move(nodes), ElementType::Hex8, {hexes.connectivity().begin(), hexes.connectivity().end()},
                "distorted hexahedra");
  }();
  struct Case {
    std::string name;
    const Mesh* mesh;
    bool quadratic_undeforming;
  };
  const Mesh wedges = wedge_mesh(hexes), pyramids = pyramid_mesh(hexes);
  const Mesh mixed = mixed_box_mesh({12, 18, 18}, Vec3::Constant(5.0), Vec3::Zero());
  const Case cases[] = {{"linear tets", &tets, false},
                        {"10-node tets, corner rule", &quadratic, false},
                        {"10-node tets, quadratic undeforming", &quadratic, true},
                        {"hexahedra", &hexes, false},
                        {"hexahedra, distorted", &distorted_hexes, false},
                        {"wedges", &wedges, false},
                        {"pyramids", &pyramids, false},
                        {"mixed", &mixed, false}};
  const double tolerances[] = {1e-9, 1e-6, 1e-4, 1e-3, 1e-2};
  int done = 0;
  for (const double depth : {5.0, 20.0}) {
    const IndentationParameters press = demo::probe_indentation(geometry, 30.0, depth);
    const ImagePlane p = demo::probe(geometry, 30.0, depth).image_plane();
    for (const Case& c : cases) {
      const std::vector<Vec3> x = indented(*c.mesh, press);
      Slicer s(*c.mesh, volume);
      SliceOptions o = linear;
      o.quadratic_undeforming = c.quadratic_undeforming;
      const auto [slicer_ms, floor_ms] = alternating_medians(
          frames, [&] { s.slice(p, x, o, image); }, [&] { affine_reslice(volume, p, o, image); });
      const SliceStats st = s.stats();
      const bool curved =
          c.quadratic_undeforming || c.mesh->is_mixed() || visit_element(c.mesh->element_type(), [](auto element) {
            return decltype(element)::kPixelMapping == PixelMapping::PerPixel;
          });
      json row{{"elements", c.name},
               {"indentation_mm", depth},
               {"count", c.mesh->num_elements()},
               {"cut_elements", st.cut_elements},
               {"slicer_ms", slicer_ms},
               {"floor_ms", floor_ms},
               {"pixels_inside", st.pixels_inside},
               {"newton_per_pixel", double(st.newton_iterations) / double(std::max<std::int64_t>(st.pixels_inside, 1))},
               {"newton_max", st.max_newton_iterations},
               {"reassigned", st.reassigned_pixels},
               {"unresolved", st.unresolved_pixels},
               {"hull_searched", st.hull_searched_elements},
               {"hull_pixels", st.hull_pixels},
               {"corner_rule_gap_mean_mm", 0.0},
               {"corner_rule_gap_max_mm", 0.0}};
      // The corner rule's error against quadratic undeforming: rest positions of the pixels
      // both map, in mm.
      if (c.quadratic_undeforming) {
        SliceOptions corner = o, exact = o;
        corner.quadratic_undeforming = false;
        corner.rest_points = exact.rest_points = true;
        SliceImage a, b;
        s.slice(p, x, corner, a);
        s.slice(p, x, exact, b);
        double gap_mean = 0.0, gap_max = 0.0;
        std::int64_t both = 0;
        for (std::size_t k = 0; 3 * k < a.rest_points.size(); ++k) {
          const Vec3 pa = Eigen::Map<const Vec3>(&a.rest_points[3 * k]),
                     pb = Eigen::Map<const Vec3>(&b.rest_points[3 * k]);
          if (!pa.allFinite() || !pb.allFinite()) continue;
          const double d = (pa - pb).norm();
          gap_mean += d, gap_max = std::max(gap_max, d), ++both;
        }
        row["corner_rule_gap_mean_mm"] = gap_mean / double(std::max<std::int64_t>(both, 1));
        row["corner_rule_gap_max_mm"] = gap_max;
      }
      if (curved) {
        // Each tolerance against the tightest: the worst rest-position error over the pixels both map.
        SliceOptions tight = o;
        tight.rest_points = true;
        tight.map_tolerance_mm = kMinMapTolerance;
        SliceImage reference, a;
        s.slice(p, x, tight, reference);
        for (const double tolerance : tolerances) {
          SliceOptions loose = tight;
          loose.map_tolerance_mm = tolerance;
          s.slice(p, x, loose, a);
          const SliceStats at = s.stats();
          double worst = 0.0;
          for (std::size_t k = 0; 3 * k < a.rest_points.size(); ++k) {
            const Vec3 pa = Eigen::Map<const Vec3>(&a.rest_points[3 * k]);
            const Vec3 pb = Eigen::Map<const Vec3>(&reference.rest_points[3 * k]);
            if (pa.allFinite() && pb.allFinite()) worst = std::max(worst, (pa - pb).norm());
          }
          loose.rest_points = false;
          const auto [tolerance_ms, tolerance_floor_ms] = alternating_medians(
              frames, [&] { s.slice(p, x, loose, image); }, [&] { affine_reslice(volume, p, o, image); });
          row["map_tolerance"].push_back(
              {{"tolerance_mm", tolerance},
               {"ms", tolerance_ms},
               {"floor_ms", tolerance_floor_ms},
               {"worst_error_mm", worst},
               {"newton_per_pixel",
                double(at.newton_iterations) / double(std::max<std::int64_t>(at.pixels_inside, 1))}});
        }
      }
      rows.push_back(row);
      progress(++done / (2.0 * static_cast<double>(std::size(cases))));
    }
  }
  return rows;
}

void print_element_types(const json& rows) {
  fmt::print(
      "\n| elements | indentation mm | count | cut | slicer ms | floor ms | pixels inside | Newton per pixel (max) | "
      "moved | unresolved | hull-searched cells / pixels found there | corner rule off by (mean / max mm) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const json& r : rows)
    fmt::print("| {} | {} | {} | {} | {:.3f} | {:.3f} | {} | {:.2f} ({}) | {} | {} | {} / {} | {} |\n",
               r["elements"].get<std::string>(), r["indentation_mm"].get<double>(), r["count"].get<int>(),
               r["cut_elements"].get<int>(), r["slicer_ms"].get<double>(), r["floor_ms"].get<double>(),
               r["pixels_inside"].get<std::int64_t>(), r["newton_per_pixel"].get<double>(), r["newton_max"].get<int>(),
               r["reassigned"].get<std::int64_t>(), r["unresolved"].get<std::int64_t>(),
               r["hull_searched"].get<std::int64_t>(), r["hull_pixels"].get<std::int64_t>(),
               r["corner_rule_gap_max_mm"].get<double>() > 0
                   ? fmt::format("{:.4f} / {:.4f}", r["corner_rule_gap_mean_mm"].get<double>(),
                                 r["corner_rule_gap_max_mm"].get<double>())
                   : std::string("-"));
  fmt::print(
      "\n| curved elements | indentation mm | map tolerance mm | ms | floor ms | slicer / floor | Newton per pixel | "
      "worst rest-position error mm |\n|---|---|---|---|---|---|---|---|\n");
  for (const json& r : rows) {
    if (!r.contains("map_tolerance")) continue;
    for (const json& t : r["map_tolerance"])
      fmt::print("| {} | {} | {:g} | {:.3f} | {:.3f} | {:.1f} | {:.2f} | {:.2e} |\n", r["elements"].get<std::string>(),
                 r["indentation_mm"].get<double>(), t["tolerance_mm"].get<double>(), t["ms"].get<double>(),
                 t["floor_ms"].get<double>(), t["ms"].get<double>() / t["floor_ms"].get<double>(),
                 t["newton_per_pixel"].get<double>(), t["worst_error_mm"].get<double>());
  }
}

}  // namespace

int run_bench(const BenchArgs& args) {
  const int frames = args.quick ? 5 : args.frames;
  const int all = resolve_thread_count(0);
  const auto alternate = [](int n, std::function<void()> a, std::function<void()> b) {
    return alternating_medians(n, a, b);
  };
  if (args.only == "ultrasound") {
    const json report{{"ultrasound", bench_ultrasound(frames, args.quick, alternate)}};
    if (args.json)
      fmt::print("{}\n", report.dump(2));
    else
      print_ultrasound(report["ultrasound"]);
    return 0;
  }
  const demo::PhantomGeometry geometry;
  const IndentationParameters probe = demo::probe_indentation(geometry, 30.0, 5.0);
  const ImagePlane plane = demo::probe(geometry, 30.0, 5.0).image_plane();
  notice("bench: building the demo scene");
  const Mesh mesh = demo::phantom_mesh(geometry);
  const Volume volume = demo::phantom_bmode_volume(geometry, args.quick ? 0.5 : 0.25);
  const std::vector<Vec3> deformed = indented(mesh, probe);
  json report;
  report["scene"] = {{"nodes", mesh.num_nodes()},
                     {"tets", mesh.num_elements()},
                     {"image", {plane.size[0], plane.size[1]}},
                     {"probe_tilt_deg", 30},
                     {"indentation_mm", 5},
                     {"volume_voxels", volume.geometry().num_voxels()},
                     {"threads_all", all},
                     {"frames", frames}};

  if (args.only == "curved") {
    Progress progress("bench: element types and map tolerances");
    const json rows = bench_element_types(frames, geometry, volume, [&](double f) { progress.update(f); });
    if (args.json)
      fmt::print("{}\n", json{{"scene", report["scene"]}, {"element_types", rows}}.dump(2));
    else
      print_element_types(rows);
    return 0;
  }
  if (args.only == "scale") {
    Progress progress(scale_progress_label(args.quick));
    const json rows =
        bench_scale(frames, args.quick, geometry, volume, probe, plane, [&](double f) { progress.update(f); });
    if (args.json)
      fmt::print("{}\n", json{{"scene", report["scene"]}, {"scale", rows}}.dump(2));
    else
      print_scale(rows);
    return 0;
  }
  if (args.only == "kernels") {
    const json rows = bench_span_kernels(frames, volume, mesh, deformed, plane);
    if (args.json)
      fmt::print("{}\n", json{{"scene", report["scene"]}, {"span_kernels", rows}}.dump(2));
    else
      print_span_kernels(rows);
    return 0;
  }

  Slicer slicer(mesh, volume);
  SliceImage image;
  // 0. The span kernels against the scalar loop.
  {
    Progress progress("bench: span kernels against the scalar loop");
    report["span_kernels"] = bench_span_kernels(frames, volume, mesh, deformed, plane);
  }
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
        const double cut_ms = median_ms(frames, [&] { slicer.cut(plane, deformed, threads); });
        const double floor_ms = median_ms(frames, [&] { affine_reslice(volume, plane, o, image); });
        report["frame"].push_back({{"interpolation", interpolation_name(interp)},
                                   {"threads", threads},
                                   {"cut_elements", slicer.stats().cut_elements},
                                   {"slicer_ms", slicer_ms},
                                   {"section_rows", slicer.stats().section_rows},
                                   {"cut_ms", cut_ms},
                                   {"floor_ms", floor_ms},
                                   {"ratio", slicer_ms / floor_ms}});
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
      p.size = {std::max<std::int64_t>(1, std::llround(double(plane.size[0]) * s)),
                std::max<std::int64_t>(1, std::llround(double(plane.size[1]) * s))};
      p.spacing = {plane.spacing[0] * double(plane.size[0] - 1) / double(p.size[0] - 1),
                   plane.spacing[1] * double(plane.size[1] - 1) / double(p.size[1] - 1)};
      const double slicer_ms = median_ms(frames, [&] { slicer.slice(p, deformed, linear, image); });
      const double floor_ms = median_ms(frames, [&] { affine_reslice(volume, p, linear, image); });
      report["pixels"].push_back({{"fraction", f},
                                  {"pixels", p.num_pixels()},
                                  {"slicer_ms", slicer_ms},
                                  {"floor_ms", floor_ms},
                                  {"ns_per_pixel", 1e6 * slicer_ms / double(p.num_pixels())}});
      progress.update(++done / double(std::size(fractions)));
    }
  }
  // 3. Time against cut-element count at fixed pixels: the same scene meshed ever finer.
  {
    Progress progress("bench: time against cut-element count (remeshing)");
    const double volumes[] = {1500.0, 400.0, 100.0, 25.0};
    int done = 0;
    for (const double v : (args.quick ? std::vector<double>{1500.0, 400.0}
                                      : std::vector<double>(std::begin(volumes), std::end(volumes)))) {
      const Mesh fine = demo::phantom_mesh(geometry, v);
      const std::vector<Vec3> x = indented(fine, probe);
      Slicer s(fine, volume);
      const double slicer_ms = median_ms(frames, [&] { s.slice(plane, x, linear, image); });
      const double floor_ms = median_ms(frames, [&] { affine_reslice(volume, plane, linear, image); });
      report["cut_elements"].push_back({{"tets", fine.num_elements()},
                                        {"cut_elements", s.stats().cut_elements},
                                        {"slicer_ms", slicer_ms},
                                        {"floor_ms", floor_ms}});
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
    report["uncut_elements"] = {{"small_tets", mesh.num_elements()},
                                {"large_tets", big.num_elements()},
                                {"small_boundary_faces", mesh.boundary_faces().size()},
                                {"large_boundary_faces", big.boundary_faces().size()},
                                {"cut_elements", s.stats().cut_elements},
                                {"small_ms", base_ms},
                                {"large_ms", big_ms},
                                {"growth", big_ms / base_ms}};
  }

  // 4b. Speed at scale: a megapixel through half a million tets.
  {
    Progress progress(scale_progress_label(args.quick));
    report["scale"] =
        bench_scale(frames, args.quick, geometry, volume, probe, plane, [&](double f) { progress.update(f); });
  }

  // 5. Element types, and the map tolerance of the curved ones.
  {
    Progress progress("bench: element types and map tolerances");
    report["element_types"] = bench_element_types(frames, geometry, volume, [&](double f) { progress.update(f); });
  }

  // 6. Modalities: a convex fan against its unmasked rectangle, biplane frames, slabs, several
  // volumes through one mapping, cubic against trilinear. One thread, so that ratios are work.
  {
    Progress progress("bench: modalities (fans, biplane, slabs, volumes, cubic)");
    // A tet block and a random uint8 volume covering the whole C5-2 rectangle, so that every
    // pixel of the rectangle is inside the mesh and the fan's saving is all in the mask.
    Probe convex = probe_preset("convex-c5-2");
    convex.depth_mm = 90.0, convex.spacing_mm = 0.2;
    convex.pose = {Vec3(30.0, 45.0, 94.0), Vec3(0, 0, -1), Vec3(1, 0, 0)};
    const Mesh block = structured_tet_mesh({20, 3, 12}, Vec3(10.0, 10.0, 10.0), Vec3(-70.0, 30.0, -15.0));
    VolumeGeometry g;
    g.spacing = Vec3::Constant(0.5);
    g.origin = Vec3(-70.0, 30.0, -15.0);
    g.size = {401, 61, 241};
    std::vector<std::uint8_t> voxels(static_cast<std::size_t>(g.num_voxels()));
    std::uint32_t state = 12345;
    for (auto& v : voxels) v = static_cast<std::uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
    const Volume noise(g, std::move(voxels), "benchmark noise volume");
    const std::vector<Vec3> x(block.rest_nodes().begin(), block.rest_nodes().end());
    Slicer fan_slicer(block, noise);
    const ImagePlane fan_plane = convex.image_plane();
    const PixelMask fan = convex.field_of_view();
    SliceOptions masked = linear;
    masked.field_of_view = &fan;
    fan_slicer.slice(fan_plane, x, linear, image);
    const std::int64_t rect_inside = fan_slicer.stats().pixels_inside;
    fan_slicer.slice(fan_plane, x, masked, image);
    const std::int64_t fan_inside = fan_slicer.stats().pixels_inside;
    const auto [rect_ms, fan_ms] = alternating_medians(
        frames, [&] { fan_slicer.slice(fan_plane, x, linear, image); },
        [&] { fan_slicer.slice(fan_plane, x, masked, image); });
    const auto [rect_floor_ms, fan_floor_ms] = alternating_medians(
        frames, [&] { affine_reslice(noise, fan_plane, linear, image); },
        [&] { affine_reslice(noise, fan_plane, masked, image); });
    report["modalities"]["fan"] = {{"image", {fan_plane.size[0], fan_plane.size[1]}},
                                   {"rect_pixels_inside", rect_inside},
                                   {"fan_pixels_inside", fan_inside},
                                   {"area_fraction", double(fan.num_pixels()) / double(fan_plane.num_pixels())},
                                   {"rect_ms", rect_ms},
                                   {"fan_ms", fan_ms},
                                   {"rect_floor_ms", rect_floor_ms},
                                   {"fan_floor_ms", fan_floor_ms}};
    progress.update(0.2);

    // Biplane: the demo plane and the plane through its axis at right angles.
    ImagePlane across = plane;
    across.u = plane.v.cross(plane.u).normalized();
    across.origin = plane.origin + 0.5 * plane.spacing[0] * double(plane.size[0] - 1) * (plane.u - across.u);
    const ImagePlane planes[] = {plane, across};
    std::vector<SliceImage> two(2);
    const auto [biplane_ms, singles_ms] = alternating_medians(
        frames, [&] { slicer.slice_planes(planes, deformed, linear, two); },
        [&] {
          slicer.slice(planes[0], deformed, linear, two[0]);
          slicer.slice(planes[1], deformed, linear, two[1]);
        });
    report["modalities"]["biplane"] = {{"biplane_ms", biplane_ms}, {"two_singles_ms", singles_ms}};
    progress.update(0.4);

    // A slab of 8 samples over 4 mm against 8 single frames at the same offsets.
    SliceOptions slab = linear;
    slab.slab.thickness_mm = 4.0, slab.slab.samples = 8;
    const auto [slab_ms, eight_ms] = alternating_medians(
        frames, [&] { slicer.slice(plane, deformed, slab, image); },
        [&] {
          for (int k = 0; k < 8; ++k) {
            ImagePlane p = plane;
            p.origin += slab.slab.offset(k) * plane.normal();
            slicer.slice(p, deformed, linear, image);
          }
        });
    const auto [one_ms, floor_one_ms] = alternating_medians(
        frames, [&] { slicer.slice(plane, deformed, linear, image); },
        [&] { affine_reslice(volume, plane, linear, image); });
    report["modalities"]["slab"] = {{"samples", 8},        {"thickness_mm", 4.0},
                                    {"slab_ms", slab_ms},  {"eight_singles_ms", eight_ms},
                                    {"single_ms", one_ms}, {"single_floor_ms", floor_one_ms}};
    progress.update(0.6);

    // Two volumes on one grid through one mapping, against two slicers.
    const Volume second = demo::phantom_bmode_volume(geometry, args.quick ? 0.5 : 0.25);
    Slicer both(mesh, std::vector<const Volume*>{&volume, &second});
    Slicer other(mesh, second);
    const auto [both_ms, separate_ms] = alternating_medians(
        frames, [&] { both.slice(plane, deformed, linear, image); },
        [&] {
          slicer.slice(plane, deformed, linear, image);
          other.slice(plane, deformed, linear, image);
        });
    report["modalities"]["volumes"] = {{"two_volumes_one_mapping_ms", both_ms}, {"two_slicers_ms", separate_ms}};
    progress.update(0.8);

    for (const auto interp : {Interpolation::Linear, Interpolation::Cubic}) {
      SliceOptions o = linear;
      o.interpolation = interp;
      const auto [slicer_ms, floor_ms] = alternating_medians(
          frames, [&] { slicer.slice(plane, deformed, o, image); }, [&] { affine_reslice(volume, plane, o, image); });
      report["modalities"]["interpolation"].push_back(
          {{"interpolation", interpolation_name(interp)}, {"slicer_ms", slicer_ms}, {"floor_ms", floor_ms}});
    }
  }

  // 7. Speed against error, with an analytic reference volume: f sampled on a 0.5 mm grid, so
  // that every image can be compared with f at its pixels' exact rest positions.
  {
    Progress progress("bench: speed against error (interpolation, corner rule, slab sampling)");
    const double wavelength = 6.0;
    const auto f = [&](const Vec3& p) {
      const double k = 2.0 * std::numbers::pi / wavelength;
      return 100.0 + 40.0 * std::sin(k * p.x()) * std::cos(k * p.y()) * std::sin(k * p.z() + 0.3);
    };
    VolumeGeometry g;
    g.spacing = Vec3::Constant(0.5);
    for (int a = 0; a < 3; ++a) g.size[a] = static_cast<std::int64_t>(std::llround(geometry.size[a] / 0.5)) + 1;
    std::vector<float> voxels;
    voxels.reserve(static_cast<std::size_t>(g.num_voxels()));
    for (std::int64_t k = 0; k < g.size[2]; ++k)
      for (std::int64_t j = 0; j < g.size[1]; ++j)
        for (std::int64_t i = 0; i < g.size[0]; ++i)
          voxels.push_back(static_cast<float>(f(g.world_from_index(Vec3(double(i), double(j), double(k))))));
    const Volume analytic(g, std::move(voxels), "analytic volume");
    struct Error {
      double rms = 0, max = 0;
      std::int64_t pixels = 0;
    };
    const auto error_against = [](const SliceImage& a, const std::function<double(std::size_t)>& truth) {
      Error e;
      for (std::size_t k = 0; k < a.intensity.size(); ++k) {
        if (a.element_ids[k] < 0) continue;
        const double t = truth(k);
        if (std::isnan(t)) continue;  // no reference here
        const double d = double(a.intensity[k]) - t;
        e.rms += d * d, e.max = std::max(e.max, std::abs(d)), ++e.pixels;
      }
      e.rms = std::sqrt(e.rms / double(std::max<std::int64_t>(e.pixels, 1)));
      return e;
    };
    // f where the rest position is inside the hull of voxel centres (beyond it the background is
    // sampled by rule, up to the 1e-9 tolerance of a pixel on the mesh boundary).
    const auto f_inside = [&](const Vec3& rest) {
      const Vec3 q = g.index_from_world(rest);
      const bool inside =
          rest.allFinite() && (q.array() >= 0.0).all() &&
          (q.array() <= Vec3(double(g.size[0] - 1), double(g.size[1] - 1), double(g.size[2] - 1)).array()).all();
      return inside ? f(rest) : std::numeric_limits<double>::quiet_NaN();
    };
    // Interpolation order: f at each pixel's exact rest position (linear tets map exactly).
    Slicer exact(mesh, analytic);
    for (const auto interp : {Interpolation::Nearest, Interpolation::Linear, Interpolation::Cubic}) {
      SliceOptions o = linear;
      o.interpolation = interp;
      o.element_ids = o.rest_points = true;
      SliceImage a;
      exact.slice(plane, deformed, o, a);
      const Error e =
          error_against(a, [&](std::size_t k) { return f_inside(Eigen::Map<const Vec3>(&a.rest_points[3 * k])); });
      o.element_ids = o.rest_points = false;
      const double ms = median_ms(frames, [&] { exact.slice(plane, deformed, o, image); });
      report["accuracy"]["interpolation"].push_back(
          {{"interpolation", interpolation_name(interp)}, {"ms", ms}, {"rms", e.rms}, {"max", e.max}});
    }
    progress.update(0.3);
    // The corner rule on 10-node tets (20 mm indentation) against the curved element's exact map.
    {
      const Mesh tets = structured_tet_mesh({7, 10, 10}, Vec3(60.0 / 7, 9.0, 9.0), Vec3::Zero());
      const Mesh quadratic = quadratic_tet_mesh(tets);
      const IndentationParameters press = demo::probe_indentation(geometry, 30.0, 20.0);
      const ImagePlane p = demo::probe(geometry, 30.0, 20.0).image_plane();
      const std::vector<Vec3> x = indented(quadratic, press);
      Slicer s(quadratic, analytic);
      for (const bool curved : {false, true}) {
        SliceOptions o = linear;
        o.quadratic_undeforming = curved;
        o.element_ids = o.rest_points = true;
        SliceImage a, reference;
        s.slice(p, x, o, a);
        SliceOptions ref = o;
        ref.quadratic_undeforming = true;
        s.slice(p, x, ref, reference);
        // Against f at the exact rest position (the curved map, solved to 1e-12 by Newton).
        const Error e = error_against(
            a, [&](std::size_t k) { return f_inside(Eigen::Map<const Vec3>(&reference.rest_points[3 * k])); });
        o.element_ids = o.rest_points = false;
        const double ms = median_ms(frames, [&] { s.slice(p, x, o, image); });
        report["accuracy"]["tet10"].push_back({{"mapping", curved ? "quadratic undeforming" : "corner rule"},
                                               {"ms", ms},
                                               {"rms", e.rms},
                                               {"max", e.max}});
      }
    }
    progress.update(0.6);
    // Slab sampling: a 4 mm mean slab of N samples against one of 129.
    {
      SliceOptions o = linear;
      o.element_ids = true;
      o.slab.thickness_mm = 4.0;
      o.slab.samples = 129;
      SliceImage reference;
      exact.slice(plane, deformed, o, reference);
      for (const int n : {2, 3, 5, 9, 17}) {
        o.slab.samples = n;
        SliceImage a;
        exact.slice(plane, deformed, o, a);
        const Error e = error_against(a, [&](std::size_t k) {
          return reference.element_ids[k] >= 0 ? double(reference.intensity[k])
                                               : std::numeric_limits<double>::quiet_NaN();
        });
        SliceOptions timed = o;
        timed.element_ids = false;
        const double ms = median_ms(frames, [&] { exact.slice(plane, deformed, timed, image); });
        report["accuracy"]["slab"].push_back({{"samples", n}, {"ms", ms}, {"rms", e.rms}, {"max", e.max}});
      }
    }
  }

  report["ultrasound"] = bench_ultrasound(frames, args.quick, alternate);
  if (args.json) {
    fmt::print("{}\n", report.dump(2));
    return 0;
  }
  const json& sc = report["scene"];
  fmt::print(
      "scene: {} nodes, {} tets; image {} x {}; probe tilt 30 deg, 5 mm indentation; {} frames per median; "
      "{} threads = all\n\n",
      sc["nodes"].get<int>(), sc["tets"].get<int>(), plane.size[0], plane.size[1], frames, all);
  print_span_kernels(report["span_kernels"]);
  fmt::print("\n");
  fmt::print(
      "| interpolation | threads | cut elements | slicer ms | of which cut ms | floor ms | slicer / floor |\n"
      "|---|---|---|---|---|---|---|\n");
  for (const json& r : report["frame"])
    fmt::print("| {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.2f} |\n", r["interpolation"].get<std::string>(),
               r["threads"].get<int>(), r["cut_elements"].get<int>(), r["slicer_ms"].get<double>(),
               r["cut_ms"].get<double>(), r["floor_ms"].get<double>(), r["ratio"].get<double>());
  fmt::print("\n| pixels (fraction) | slicer ms | floor ms | ns per pixel |\n|---|---|---|---|\n");
  for (const json& r : report["pixels"])
    fmt::print("| {} ({:.0f} %) | {:.3f} | {:.3f} | {:.1f} |\n", r["pixels"].get<std::int64_t>(),
               100 * r["fraction"].get<double>(), r["slicer_ms"].get<double>(), r["floor_ms"].get<double>(),
               r["ns_per_pixel"].get<double>());
  fmt::print("\n| mesh tets | cut elements | slicer ms | floor ms |\n|---|---|---|---|\n");
  for (const json& r : report["cut_elements"])
    fmt::print("| {} | {} | {:.3f} | {:.3f} |\n", r["tets"].get<int>(), r["cut_elements"].get<int>(),
               r["slicer_ms"].get<double>(), r["floor_ms"].get<double>());
  const json& u = report["uncut_elements"];
  fmt::print(
      "\n| mesh | tets | boundary faces | slicer ms |\n|---|---|---|---|\n| phantom | {} | {} | {:.3f} |\n"
      "| phantom + far block | {} | {} | {:.3f} |\n\ngrowth: {:.3f}x\n",
      u["small_tets"].get<int>(), u["small_boundary_faces"].get<int>(), u["small_ms"].get<double>(),
      u["large_tets"].get<int>(), u["large_boundary_faces"].get<int>(), u["large_ms"].get<double>(),
      u["growth"].get<double>());
  print_scale(report["scale"]);
  print_element_types(report["element_types"]);
  const json& m = report["modalities"];
  const json& fan = m["fan"];
  const double fraction = fan["area_fraction"].get<double>();
  fmt::print(
      "\n| convex C5-2 fan, {} x {} pixels | slicer ms | floor ms | pixels sampled |\n|---|---|---|---|\n"
      "| whole rectangle | {:.3f} | {:.3f} | {} |\n| field of view ({:.1f} % of it) | {:.3f} | {:.3f} | {} |\n"
      "| fan / rectangle | {:.3f} | {:.3f} | |\n",
      fan["image"][0].get<int>(), fan["image"][1].get<int>(), fan["rect_ms"].get<double>(),
      fan["rect_floor_ms"].get<double>(), fan["rect_pixels_inside"].get<std::int64_t>(), 100 * fraction,
      fan["fan_ms"].get<double>(), fan["fan_floor_ms"].get<double>(), fan["fan_pixels_inside"].get<std::int64_t>(),
      fan["fan_ms"].get<double>() / fan["rect_ms"].get<double>(),
      fan["fan_floor_ms"].get<double>() / fan["rect_floor_ms"].get<double>());
  fmt::print(
      "\n| frame | ms | against separate frames |\n|---|---|---|\n"
      "| biplane (2 planes, one call) | {:.3f} | {:.3f} of 2 single frames |\n"
      "| slab, 8 samples over 4 mm | {:.3f} | {:.3f} of 8 single frames ({:.2f} single frames; a single frame is "
      "{:.2f} floors) |\n"
      "| 2 volumes through one mapping | {:.3f} | {:.3f} of 2 slicers |\n",
      m["biplane"]["biplane_ms"].get<double>(),
      m["biplane"]["biplane_ms"].get<double>() / m["biplane"]["two_singles_ms"].get<double>(),
      m["slab"]["slab_ms"].get<double>(),
      m["slab"]["slab_ms"].get<double>() / m["slab"]["eight_singles_ms"].get<double>(),
      m["slab"]["slab_ms"].get<double>() / m["slab"]["single_ms"].get<double>(),
      m["slab"]["single_ms"].get<double>() / m["slab"]["single_floor_ms"].get<double>(),
      m["volumes"]["two_volumes_one_mapping_ms"].get<double>(),
      m["volumes"]["two_volumes_one_mapping_ms"].get<double>() / m["volumes"]["two_slicers_ms"].get<double>());
  fmt::print("\n| interpolation | slicer ms | floor ms |\n|---|---|---|\n");
  for (const json& r : m["interpolation"])
    fmt::print("| {} | {:.3f} | {:.3f} |\n", r["interpolation"].get<std::string>(), r["slicer_ms"].get<double>(),
               r["floor_ms"].get<double>());
  const json& acc = report["accuracy"];
  fmt::print(
      "\nspeed against error, analytic volume (100 + 40 sin sin sin, 6 mm wavelength, 0.5 mm voxels; grey levels):\n"
      "\n| what | variant | ms | RMS error | max error |\n|---|---|---|---|---|\n");
  for (const json& r : acc["interpolation"])
    fmt::print("| interpolation | {} | {:.3f} | {:.4f} | {:.4f} |\n", r["interpolation"].get<std::string>(),
               r["ms"].get<double>(), r["rms"].get<double>(), r["max"].get<double>());
  for (const json& r : acc["tet10"])
    fmt::print("| 10-node tets, 20 mm indentation | {} | {:.3f} | {:.4f} | {:.4f} |\n", r["mapping"].get<std::string>(),
               r["ms"].get<double>(), r["rms"].get<double>(), r["max"].get<double>());
  for (const json& r : acc["slab"])
    fmt::print("| 4 mm mean slab, against 129 samples | {} samples | {:.3f} | {:.4f} | {:.4f} |\n",
               r["samples"].get<int>(), r["ms"].get<double>(), r["rms"].get<double>(), r["max"].get<double>());
  print_ultrasound(report["ultrasound"]);
  return 0;
}

}  // namespace warpslice::cli
