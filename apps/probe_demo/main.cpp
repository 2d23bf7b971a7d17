// warpslice-probe: move an ultrasound probe over deforming tissue and watch the image live.
#include <cstdio>
#include <exception>
#include <optional>

#include <CLI/CLI.hpp>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include "probe_app.hpp"
#include "screenshot.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"warpslice-probe: a live ultrasound probe over a deforming phantom (B-mode through the deformation)"};
  std::optional<std::filesystem::path> scene, screenshot;
  int frames = 30, width = 1400, height = 800;
  cli.add_option("--scene", scene, "scene JSON (as for `warpslice run`); default: the demo phantom");
  cli.add_option("--screenshot", screenshot, "draw --frames frames, save the window as PNG and quit");
  cli.add_option("--frames", frames, "frames before the screenshot")->check(CLI::Range(1, 100000));
  cli.add_option("--width", width, "window width")->check(CLI::Range(320, 8192));
  cli.add_option("--height", height, "window height")->check(CLI::Range(240, 8192));
  CLI11_PARSE(cli, argc, argv);

  if (!glfwInit()) {
    std::fprintf(stderr, "warpslice-probe: error: cannot open a window (no display? run under xvfb-run)\n");
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* window = glfwCreateWindow(width, height, "warpslice probe", nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "warpslice-probe: error: cannot create an OpenGL 3.3 window\n");
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // the layout below, every time
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330");
  int status = 0;
  try {
    warpslice::probe_demo::ProbeApp app(scene);
    for (int frame = 0; !glfwWindowShouldClose(window); ++frame) {
      glfwPollEvents();
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      // Three panes side by side on first show: image, 3-D view, controls below.
      const float w = float(width), h = float(height);
      ImGui::SetNextWindowPos(ImVec2(0, 0), ImGuiCond_FirstUseEver);
      ImGui::SetNextWindowSize(ImVec2(0.45f * w, 0.8f * h), ImGuiCond_FirstUseEver);
      ImGui::Begin("Image");
      ImGui::End();
      ImGui::SetNextWindowPos(ImVec2(0.45f * w, 0), ImGuiCond_FirstUseEver);
      ImGui::SetNextWindowSize(ImVec2(0.55f * w, 0.8f * h), ImGuiCond_FirstUseEver);
      ImGui::Begin("3-D view");
      ImGui::End();
      ImGui::SetNextWindowPos(ImVec2(0, 0.8f * h), ImGuiCond_FirstUseEver);
      ImGui::SetNextWindowSize(ImVec2(w, 0.2f * h), ImGuiCond_FirstUseEver);
      app.frame(glfwGetTime());
      ImGui::Render();
      int fb_width = 0, fb_height = 0;
      glfwGetFramebufferSize(window, &fb_width, &fb_height);
      glViewport(0, 0, fb_width, fb_height);
      glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      if (screenshot && frame + 1 >= frames) {
        warpslice::probe_demo::write_screenshot(*screenshot, fb_width, fb_height);
        std::printf("wrote %s (%d x %d)\n", screenshot->c_str(), fb_width, fb_height);
        break;
      }
      glfwSwapBuffers(window);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warpslice-probe: error: %s\n", e.what());
    status = 1;
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}
