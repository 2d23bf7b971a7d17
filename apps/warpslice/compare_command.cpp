// warpslice compare: the same probe-indentation sequence through every deformation model and
// mesh size, against a fine reference: time per frame, displacement error and image error.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "svg_plot.hpp"
#include "terminal.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/output_set.hpp"
#include "warpslice/meshing/structured_mesh.hpp"
#include "warpslice/models/model_factory.hpp"
#include "warpslice/models/probe_condensation.hpp"
#include "warpslice/scene/demo_phantom.hpp"

namespace warpslice::cli {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Normalized mutual information (H(A) + H(B)) / H(A, B) over pixels inside both images, 64 bins.
double normalized_mutual_information(const SliceImage& a, const SliceImage& b) {
  constexpr int kBins = 64;
  std::vector<double> joint(kBins * kBins, 0.0), pa(kBins, 0.0), pb(kBins, 0.0);
  double count = 0;
  for (std::size_t k = 0; k < a.intensity.size(); ++k) {
    if (a.element_ids[k] < 0 || b.element_ids[k] < 0) continue;
    const int i = std::clamp(static_cast<int>(a.intensity[k] / 256.0f * kBins), 0, kBins - 1);
    const int j = std::clamp(static_cast<int>(b.intensity[k] / 256.0f * kBins), 0, kBins - 1);
    joint[i * kBins + j] += 1, pa[i] += 1, pb[j] += 1, count += 1;
  }
  auto entropy = [count](const std::vector<double>& p) {
    double h = 0;
    for (double c : p)
      if (c > 0) h -= c / count * std::log(c / count);
    return h;
  };
  return count > 0 ? (entropy(pa) + entropy(pb)) / entropy(joint) : 0.0;
}

// Mean squared intensity difference over pixels inside both images.
double mean_squared_difference(const SliceImage& a, const SliceImage& b) {
  double sum = 0, count = 0;
  for (std::size_t k = 0; k < a.intensity.size(); ++k)
    if (a.element_ids[k] >= 0 && b.element_ids[k] >= 0) {
      const double d = a.intensity[k] - b.intensity[k];
      sum += d * d, count += 1;
    }
  return count > 0 ? sum / count : 0.0;
}

// Largest distance between the rest points two images map the same pixel to.
double largest_rest_point_gap(const SliceImage& a, const SliceImage& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.element_ids.size(); ++k)
    if (a.element_ids[k] >= 0 && b.element_ids[k] >= 0)
      worst = std::max(
          worst,
          (Eigen::Map<const Vec3>(&a.rest_points[3 * k]) - Eigen::Map<const Vec3>(&b.rest_points[3 * k])).norm());
  return worst;
}

struct Run {
  std::string model;
  std::string elements = "linear tets";
  std::size_t nodes = 0, tets = 0;
  double setup_ms = 0, frame_ms = 0;
  int iterations = 0;  // over the whole path
  std::size_t steps = 0;
  bool converged = true;
  double largest_displacement = 0;  // mm, over all frames
  std::vector<SliceImage> frames;
};

}  // namespace

int run_compare(const CompareArgs& args) {
  // The plot's place is checked before minutes of work, not after.
  OutputSet outputs;
  if (args.svg) {
    if (file_extension(*args.svg) != ".svg")
      throw InputError(fmt::format("{}: the plot is written as .svg", args.svg->string()));
    outputs.claim(*args.svg, "plot");
  }
  const demo::PhantomGeometry geometry;
  const double tilt = 30.0;
  // Images are compared at every whole millimetre; between them the timed runs follow the probe
  // in 0.1 mm steps, a probe moving 10 mm/s sampled at 100 frames per second (the smooth path a
  // real-time simulator warm-starts along). The reference, converged tightly at each image, takes
  // the images' steps only: its equilibria do not depend on the path.
  std::vector<double> depths;
  for (int d = 0; d <= 10; ++d) depths.push_back(d);
  constexpr int kStepsPerImage = 10;
  notice("compare: building the reference volume");
  const Volume volume = demo::phantom_bmode_volume(geometry, 0.5);
  SliceOptions options;
  options.element_ids = options.rest_points = true;

  auto run_model = [&](const std::string& model, const Mesh& mesh, int steps_per_image, Progress* progress = nullptr) {
    Run run;
    run.model = model;
    run.elements = describe_elements(mesh);
    run.nodes = mesh.num_nodes(), run.tets = mesh.num_elements();
    const MaterialMap materials = demo::phantom_materials(mesh);
    const auto fixed = demo::bottom_nodes(mesh);
    Slicer slicer(mesh, volume);
    std::vector<double> frame_ms;
    std::vector<Vec3> u(mesh.num_nodes());
    auto slice = [&](double depth) {
      for (const Vec3& d : u) run.largest_displacement = std::max(run.largest_displacement, d.norm());
      std::vector<Vec3> x(mesh.num_nodes());
      for (std::size_t n = 0; n < x.size(); ++n) x[n] = mesh.rest_nodes()[n] + u[n];
      run.frames.emplace_back();
      slicer.slice(demo::probe(geometry, tilt, depth).image_plane(), x, options, run.frames.back());
    };
    std::vector<double> path;
    for (std::size_t k = 0; k + 1 < depths.size(); ++k)
      for (int s = 0; s < steps_per_image; ++s)
        path.push_back(depths[k] + (depths[k + 1] - depths[k]) * s / steps_per_image);
    path.push_back(depths.back());
    auto at_image = [&](std::size_t step) { return step % static_cast<std::size_t>(steps_per_image) == 0; };
    if (model == "linear-fast") {
      const auto start = Clock::now();
      const ProbeCondensation fem(mesh, materials, fixed,
                                  probe_candidates(mesh, demo::probe_face(geometry, tilt, 0), 10.0));
      run.setup_ms = ms_since(start);
      for (std::size_t step = 0; step < path.size(); ++step) {
        const ProbeFace probe = demo::probe_face(geometry, tilt, path[step]);
        const auto frame = Clock::now();
        fem.displacements(probe_contact(mesh, probe), {}, u);
        frame_ms.push_back(ms_since(frame));
        if (at_image(step)) slice(path[step]);
      }
    } else {
      // "linear-full", "linear-b-bar", "corotational", "corotational-b-bar", "mass-spring".
      const bool b_bar = model.ends_with("-b-bar");
      const std::string kind = model.starts_with("linear") ? "linear"
                               : b_bar                     ? model.substr(0, model.size() - 6)
                                                           : model;
      const auto start = Clock::now();
      auto fem = make_deformation_model(kind, mesh, materials,
                                        b_bar ? VolumetricIntegration::MeanDilatation : VolumetricIntegration::Full);
      run.setup_ms = ms_since(start);
      for (std::size_t step = 0; step < path.size(); ++step) {
        const ProbeFace probe = demo::probe_face(geometry, tilt, path[step]);
        BoundaryConditions bc;
        bc.fixed = fixed;
        bc.prescribed = probe_contact(mesh, probe);
        const auto frame = Clock::now();
        fem->set_boundary_conditions(bc);
        const SolveReport report = fem->solve();
        frame_ms.push_back(ms_since(frame));
        run.iterations += report.iterations;
        run.converged = run.converged && report.converged;
        std::copy(fem->displacements().begin(), fem->displacements().end(), u.begin());
        if (at_image(step)) slice(path[step]);
        if (progress) progress->update(double(step + 1) / double(path.size()));
      }
    }
    // The first frame (zero depth, and the factorization for linear-full) is setup, not a frame.
    run.setup_ms += frame_ms.front();
    frame_ms.erase(frame_ms.begin());
    run.frame_ms = median(frame_ms);
    run.steps = frame_ms.size();
    return run;
  };

  // The reference mesh is also the finest linear one, so that its rows isolate the linear
  // model's own error; the nonlinear models run on the coarser meshes.
  const std::vector<double> volumes =
      args.quick ? std::vector<double>{1500.0, 400.0} : std::vector<double>{1500.0, 400.0, 100.0, 25.0, 3.0};
  const double reference_volume = volumes.back() / (args.quick ? 4.0 : 1.0);
  notice(fmt::format("compare: reference = corotational FEM on the phantom meshed at {} mm^3", reference_volume));
  const Mesh reference_mesh = demo::phantom_mesh(geometry, reference_volume);
  const Run reference = [&] {
    Progress progress(fmt::format("compare: reference sequence ({} nodes)", reference_mesh.num_nodes()));
    return run_model("corotational", reference_mesh, 1, &progress);
  }();
  const double largest_u = reference.largest_displacement;
  json report;
  report["reference"] = {{"model", "corotational"},        {"nodes", reference.nodes},
                         {"tets", reference.tets},         {"largest_displacement_mm", largest_u},
                         {"frame_ms", reference.frame_ms}, {"converged", reference.converged}};
  report["sequence"] = {
      {"tilt_deg", tilt}, {"image_depths_mm", depths}, {"step_mm", 1.0 / kStepsPerImage}, {"image", {220, 410}}};
  const std::vector<std::string> models = {"linear-fast", "linear-full", "corotational", "mass-spring"};
  // One row of the report: a run against the reference, frame by frame at the image depths.
  const auto run_row = [&](const Run& run) {
    double gap = 0, ssd = 0, nmi = 0;
    for (std::size_t f = 0; f < depths.size(); ++f) {
      gap = std::max(gap, largest_rest_point_gap(run.frames[f], reference.frames[f]));
      ssd += mean_squared_difference(run.frames[f], reference.frames[f]) / double(depths.size());
      nmi += normalized_mutual_information(run.frames[f], reference.frames[f]) / double(depths.size());
    }
    return json{{"model", run.model},
                {"elements", run.elements},
                {"nodes", run.nodes},
                {"tets", run.tets},
                {"setup_ms", run.setup_ms},
                {"frame_ms", run.frame_ms},
                {"iterations_per_step", double(run.iterations) / double(run.steps)},
                {"converged", run.converged},
                {"displacement_error", gap / largest_u},
                {"mean_ssd", ssd},
                {"mean_nmi", nmi}};
  };
  {
    Progress progress("compare: models x meshes");
    int done = 0;
    for (double v : volumes) {
      const Mesh mesh = demo::phantom_mesh(geometry, v);
      for (const std::string& model : models) {
        const bool linear = model.rfind("linear", 0) == 0;
        if (!linear && v == reference_volume) continue;  // the reference itself
        report["runs"].push_back(run_row(run_model(model, mesh, kStepsPerImage)));
        progress.update(++done / double(volumes.size() * models.size()));
      }
    }
  }
  // Element types: every model on 10-node tets (the TetGen meshes with mid-edge nodes) and on
  // hexahedra (structured, labelled by their centres), against the same reference.
  {
    Progress progress("compare: element types");
    struct ElementRun {
      std::string model;
      std::function<Mesh()> mesh;
    };
    std::vector<ElementRun> element_runs = {
        {"linear-full", [&] { return quadratic_tet_mesh(demo::phantom_mesh(geometry, 1500.0)); }},
        {"linear-full", [&] { return quadratic_tet_mesh(demo::phantom_mesh(geometry, 400.0)); }},
        {"linear-full", [&] { return demo::phantom_hex_mesh(geometry, 5.0); }},
        {"linear-b-bar", [&] { return demo::phantom_hex_mesh(geometry, 5.0); }},
        {"linear-full", [&] { return demo::phantom_hex_mesh(geometry, 2.5); }},
        {"linear-b-bar", [&] { return demo::phantom_hex_mesh(geometry, 2.5); }},
        {"corotational", [&] { return quadratic_tet_mesh(demo::phantom_mesh(geometry, 1500.0)); }},
        {"mass-spring", [&] { return quadratic_tet_mesh(demo::phantom_mesh(geometry, 1500.0)); }},
        {"corotational", [&] { return demo::phantom_hex_mesh(geometry, 5.0); }},
        {"corotational-b-bar", [&] { return demo::phantom_hex_mesh(geometry, 5.0); }}};
    // Not mass-spring on hexahedra: near 9 mm its compressed network is close to buckling, the
    // projected tangent converges at 0.91 per iteration, and single steps take minutes
    // (docs/models.md).
    if (args.quick) element_runs.resize(3);
    int done = 0;
    for (const ElementRun& er : element_runs) {
      const Mesh mesh = er.mesh();
      report["runs"].push_back(run_row(run_model(er.model, mesh, kStepsPerImage)));
      progress.update(++done / double(element_runs.size()));
    }
  }
  if (args.svg) {
    write_file_atomically(*args.svg, speed_error_svg(report));
    outputs.commit();
    notice(fmt::format("compare: wrote {}", args.svg->string()));
  }
  if (args.json) {
    fmt::print("{}\n", report.dump(2));
    return 0;
  }
  fmt::print(
      "reference: corotational FEM, {} nodes, {} tets ({:.1f} ms per 1 mm step); probe tilt {} deg, 0 to 10 mm "
      "in {} mm steps, 220 x 410 images at every mm\n\n",
      reference.nodes, reference.tets, reference.frame_ms, tilt, 1.0 / kStepsPerImage);
  fmt::print(
      "| model | elements | nodes | elements count | setup ms | ms per step | iterations per step | displacement error "
      "| image MSD | image NMI |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  for (const json& r : report["runs"])
    fmt::print("| {}{} | {} | {} | {} | {:.1f} | {:.3f} | {:.1f} | {:.2f} % | {:.1f} | {:.3f} |\n",
               r["model"].get<std::string>(), r["converged"].get<bool>() ? "" : " (not converged)",
               r["elements"].get<std::string>(), r["nodes"].get<int>(), r["tets"].get<int>(),
               r["setup_ms"].get<double>(), r["frame_ms"].get<double>(), r["iterations_per_step"].get<double>(),
               100 * r["displacement_error"].get<double>(), r["mean_ssd"].get<double>(), r["mean_nmi"].get<double>());
  return 0;
}

}  // namespace warpslice::cli
