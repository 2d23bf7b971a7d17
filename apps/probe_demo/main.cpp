// warpslice-probe: move an ultrasound probe over deforming tissue and watch the image live; or,
// with --headless, drive the scripted path (or a tracker CSV) and write the frames.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <optional>
#include <string_view>

#include <unistd.h>

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <fmt/format.h>
#include <imgui.h>
#include <CLI/CLI.hpp>

#include "cli_validators.hpp"
#include "headless_run.hpp"
#include "probe_app.hpp"
#include "screenshot.hpp"
#include "usage_error.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/models/model_factory.hpp"

namespace {

using namespace warpslice;
using namespace warpslice::probe_demo;

int headless(const Scene& scene, const std::filesystem::path& replay_scene, const HeadlessOptions& options) {
  const HeadlessSummary s =
      run_headless(scene, options, [](const std::string& line) { fmt::print(stderr, "warpslice-probe: {}\n", line); });
  fmt::print(
      "warpslice-probe: {} frames in {} (median per frame {:.2f} ms: {:.2f} deformation, {:.2f} slicing, {:.2f} "
      "acoustics, {:.2f} display; {:.0f} frames per second)\n",
      s.frames, options.out.string(), 1e3 * s.medians.total, 1e3 * s.medians.deformation, 1e3 * s.medians.slicing,
      1e3 * s.medians.acoustics, 1e3 * s.medians.display, s.medians.total > 0 ? 1.0 / s.medians.total : 0.0);
  // warpslice run images the scene's own probe in B-mode: the same frames only without those options.
  const bool same_frames =
      !options.view.probe_preset && !options.view.modality.has_value() && source_kind(scene.source).makes_ultrasound;
  fmt::print("replay{}: warpslice run {} --trajectory {} --fps {} --reach mesh --model {}\n",
             same_frames ? " (the same frames, bit for bit)" : " (with the scene's probe, in B-mode)",
             replay_scene.string(), s.path_csv.string(), options.fps, options.model.value_or(scene.model));
  return 0;
}

int window(const Scene& scene, const std::filesystem::path& replay_scene,
           const std::optional<std::filesystem::path>& screenshot, bool builtin, int frames, double fps, int width,
           int height, const ViewOptions& view, bool live_timing) {
  if (!glfwInit()) {
    std::fprintf(stderr,
                 "warpslice-probe: error: cannot open a window (no display? use --headless, or run under xvfb-run)\n");
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* win = glfwCreateWindow(width, height, "warpslice probe", nullptr, nullptr);
  if (!win) {
    std::fprintf(stderr, "warpslice-probe: error: cannot create an OpenGL 3.3 window\n");
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(win);
  glfwSwapInterval(screenshot ? 0 : 1);
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // the layout below, every time
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(win, true);
  ImGui_ImplOpenGL3_Init("#version 330");
  int status = 0;
  try {
    std::optional<ScriptedRun> scripted;
    if (screenshot) scripted = ScriptedRun{frames, fps, !live_timing};
    ProbeApp app(scene, replay_scene, builtin, scripted, view);
    int shots = 0;
    // The interface is drawn at most kInterfaceHz times a second: without a vsync (Xvfb, some
    // drivers) it would spin as fast as it can, taking the cores the worker renders on. Input
    // wakes it early. A scripted run for pixels (--screenshot) does not wait.
    constexpr double kInterfaceHz = 60.0;
    const bool paced = !screenshot || live_timing;
    double next_frame = glfwGetTime();
    while (!glfwWindowShouldClose(win)) {
      if (paced) {
        const double wait = next_frame - glfwGetTime();
        if (wait > 0) glfwWaitEventsTimeout(wait);
        next_frame = std::max(next_frame + 1.0 / kInterfaceHz, glfwGetTime());
      }
      glfwPollEvents();
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      // Image, 3-D view side by side; the controls below.
      const float w = float(width), h = float(height);
      ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_FirstUseEver);
      ImGui::SetNextWindowSize(ImVec2(0.42f * w, 0.78f * h), ImGuiCond_FirstUseEver);
      ImGui::Begin("Image");
      ImGui::End();
      ImGui::SetNextWindowPos(ImVec2(0.42f * w, 0), ImGuiCond_FirstUseEver);
      ImGui::SetNextWindowSize(ImVec2(0.58f * w, 0.78f * h), ImGuiCond_FirstUseEver);
      ImGui::Begin("3-D view");
      ImGui::End();
      ImGui::SetNextWindowPos(ImVec2(0, 0.78f * h), ImGuiCond_FirstUseEver);
      ImGui::SetNextWindowSize(ImVec2(w, 0.22f * h), ImGuiCond_FirstUseEver);
      ImGui::Begin("Controls");
      ImGui::End();
      const bool ok = app.frame(glfwGetTime());
      ImGui::Render();
      int fb_width = 0, fb_height = 0;
      glfwGetFramebufferSize(win, &fb_width, &fb_height);
      glViewport(0, 0, fb_width, fb_height);
      glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      if (!ok) {
        status = 1;
        break;
      }
      // Two more interface frames after the last scripted image, so the panels show its numbers.
      if (screenshot && app.scripted_frames_done() >= frames && ++shots > 2) {
        write_screenshot(*screenshot, fb_width, fb_height);
        const ImagePanelReport& r = app.report();
        const StageMedians m = app.scripted_timings().medians();
        std::filesystem::path report = *screenshot;
        report.replace_extension(".json");
        write_file_atomically(
            report,
            fmt::format("{{\"window\": [{}, {}], \"image\": {{\"x\": {}, \"y\": {}, \"scale\": {}, "
                        "\"width\": {}, \"height\": {}}}, \"frames_drawn\": {}, "
                        "\"images_shown\": {}, \"last_sequence\": {}, \"scripted_frames\": {}, "
                        "\"scripted_seconds\": {:.4f}, \"interface_frames\": {}, \"interface_seconds\": {:.4f}, "
                        "\"median_ms\": {{\"deformation\": {:.3f}, "
                        "\"slicing\": {:.3f}, \"acoustics\": {:.3f}, \"display\": {:.3f}}}}}\n",
                        fb_width, fb_height, r.x, r.y, r.scale, r.width, r.height, r.frames_drawn, r.images_shown,
                        r.last_sequence, app.scripted_frames_done(), r.scripted_seconds, r.interface_frames,
                        r.interface_seconds, 1e3 * m.deformation, 1e3 * m.slicing, 1e3 * m.acoustics, 1e3 * m.display));
        std::printf("wrote %s (%d x %d) and %s\n", screenshot->c_str(), fb_width, fb_height, report.c_str());
        break;
      }
      if (app.take_screenshot_request()) {
        write_screenshot("probe_screenshot.png", fb_width, fb_height);
        std::printf("wrote probe_screenshot.png\n");
      }
      glfwSwapBuffers(win);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warpslice-probe: error: %s\n", e.what());
    status = 1;
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(win);
  glfwTerminate();
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenMP's idle threads spin for a while after each parallel loop. Beside a window that wants
  // the same cores (and, under Xvfb, a software rasterizer) that spinning starved the interface:
  // 10 images a second instead of 36 with corotational FEM on two cores. libgomp reads its wait
  // policy once, when it loads, so the policy is set by starting again with it in the
  // environment (the user's own setting is kept). Headless runs keep the default.
  bool wants_window = true;
  for (int k = 1; k < argc; ++k) wants_window &= std::string_view(argv[k]) != "--headless";
  if (wants_window && !std::getenv("OMP_WAIT_POLICY")) {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);  // returns only on failure: then go on as we are
  }
  CLI::App cli{
      "warpslice-probe: a live ultrasound probe over deforming tissue (B-mode, or CT/MR slices, through the "
      "deformation)"};
  std::optional<std::filesystem::path> scene_file, screenshot, trajectory;
  std::optional<std::string> model;
  std::filesystem::path out = "probe_frames";
  bool headless_run = false, live_timing = false;
  int frames = 60, width = 1400, height = 820;
  double fps = 30.0;
  cli.add_option("--scene", scene_file, "scene JSON (as for `warpslice run`); default: the demo phantom");
  cli.add_flag("--headless", headless_run,
               "no window: drive the scripted path (or --trajectory) and write the frames to --out");
  cli.add_option("--out", out, "folder for the headless frames, their path (probe_path.csv) and timings.json");
  cli.add_option("--trajectory", trajectory, "headless: a tracker CSV to drive instead of the scripted path");
  cli.add_option("--screenshot", screenshot,
                 "open the window, run --frames frames of the scripted path, save it as PNG "
                 "(and the image panel's place as .json) and quit");
  cli.add_flag("--live-timing", live_timing,
               "with --screenshot: do not wait for each image (as a live hand), to time "
               "the window; the .json gives the image and interface rates");
  auto* frames_option =
      cli.add_option("--frames", frames,
                     "frames of the scripted path (with --trajectory: at most this many; default all)")
          ->check(cli::integer_in(1, 100000));
  cli.add_option("--fps", fps, "frame rate of the scripted path and of a replay")->check(cli::positive_number());
  cli.add_option("--model", model, "deformation model instead of the scene's")
      ->check(cli::one_of(model_names(kDeformationModels)));
  std::optional<std::string> probe, modality, window_preset;
  std::vector<std::string> overlays;
  cli.add_option("--probe", probe, "probe preset instead of the scene's probe")
      ->check(cli::one_of(probe_preset_names()));
  cli.add_option("--modality", modality,
                 "bmode (default) or slice: the scene's volume (CT, labels, echo) through the "
                 "deformation")
      ->check(cli::one_of({"bmode", "slice"}));
  cli.add_option("--window", window_preset, "CT window preset of a slice")
      ->check(cli::one_of(ct_window_preset_names()));
  cli.add_option("--overlay", overlays, "ids, edges, inverted (default) or none; repeatable")
      ->check(cli::one_of({"ids", "edges", "inverted", "none"}));
  cli.add_option("--width", width, "window width")->check(cli::integer_in(320, 8192));
  cli.add_option("--height", height, "window height")->check(cli::integer_in(240, 8192));
  constexpr std::string_view kProgram = "warpslice-probe";
  if (const auto status = cli::parse_command_line(cli, argc, argv, kProgram)) return *status;
  if (trajectory && !headless_run) return cli::usage_error(kProgram, "--trajectory needs --headless");
  ViewOptions view;
  view.probe_preset = probe;
  view.window_preset = window_preset;
  if (modality) view.modality = *modality == "slice" ? Modality::VolumeSlice : Modality::Ultrasound;
  if (!overlays.empty()) {
    Overlays o;
    o.inverted = false;
    for (const std::string& name : overlays) {
      o.element_ids |= name == "ids";
      o.mesh_edges |= name == "edges";
      o.inverted |= name == "inverted";
    }
    view.overlays = o;
  }
  try {
    Scene scene = scene_file ? read_scene_file(*scene_file) : default_probe_scene();
    if (model) scene.model = *model;
    if (!source_kind(scene.source).makes_ultrasound && view.modality == Modality::Ultrasound)
      throw InputError(fmt::format("{}: an mr source makes no ultrasound: --modality slice only", scene.file.string()));
    std::filesystem::path replay_scene = scene_file ? *scene_file : std::filesystem::path("probe_scene.json");
    if (headless_run) {
      HeadlessOptions options;
      options.frames = trajectory && frames_option->count() == 0 ? 0 : frames;  // 0: all the recording's frames
      options.fps = fps;
      options.trajectory = trajectory;
      options.out = out;
      options.model = model;
      options.view = view;
      if (!scene_file) replay_scene = out / "probe_scene.json";
      const int status = headless(scene, replay_scene, options);
      // The built-in scene beside its frames, for the replay: written once they are.
      if (!scene_file) write_file_atomically(replay_scene, default_probe_scene_json());
      return status;
    }
    return window(scene, replay_scene, screenshot, !scene_file, frames, fps, width, height, view, live_timing);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "warpslice-probe: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warpslice-probe: error: %s\n", printable(e.what(), 2000).c_str());
    return 1;
  }
}
