#include "probe_app.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <fmt/format.h>
#include <imgui.h>

#include "headless_run.hpp"
#include "scripted_path.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/modalities/scan_geometry.hpp"
#include "warpslice/models/model_factory.hpp"

namespace warpslice::probe_demo {
namespace {

const int kSampleCounts[] = {1, 3, 5, 7};

}  // namespace

ProbeApp::ProbeApp(Scene scene, std::filesystem::path replay_scene, bool builtin, std::optional<ScriptedRun> scripted,
                   ViewOptions view)
    : m_scene(std::move(scene)),
      m_replay_scene(std::move(replay_scene)),
      m_builtin(builtin),
      m_scripted(scripted),
      m_view_options(std::move(view)),
      m_worker(m_scene) {
  glGenTextures(1, &m_texture);
  glBindTexture(GL_TEXTURE_2D, m_texture);
  // A scripted run draws the image at whole multiples of its pixels, each exactly as rendered
  // (the screenshot test compares them); live, it fills the pane, smoothly scaled.
  const GLint filter = m_scripted ? GL_NEAREST : GL_LINEAR;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
}

ProbeApp::~ProbeApp() { glDeleteTextures(1, &m_texture); }

std::optional<std::string> ProbeApp::load_error() const { return m_load_error; }

bool ProbeApp::take_screenshot_request() {
  const bool r = m_screenshot_request;
  m_screenshot_request = false;
  return r;
}

bool ProbeApp::start() {
  if (m_started) return true;
  if (m_worker.failed()) {
    if (!m_load_error) {
      m_load_error = m_worker.status();
      fmt::print(stderr, "warpslice-probe: error: {}\n", *m_load_error);
    }
    return false;
  }
  const auto settings = m_worker.initial_settings();
  const auto pose = m_worker.start_pose();
  const Mesh* mesh = m_worker.mesh();
  if (!settings || !pose || !mesh) return false;
  m_settings = *settings;
  apply_view_options(m_view_options, m_settings);
  if (m_view_options.probe_preset) {
    const std::vector<std::string> names = probe_preset_names();
    m_preset = static_cast<int>(std::find(names.begin(), names.end(), *m_view_options.probe_preset) - names.begin());
  }
  {
    const std::vector<std::string> names = ct_window_preset_names();
    const std::string shown = m_view_options.window_preset.value_or(kDefaultCtWindowPreset);
    m_window_preset = static_cast<int>(std::find(names.begin(), names.end(), shown) - names.begin());
  }
  m_surface = std::make_unique<SurfaceFollower>(*mesh);
  m_controller = std::make_unique<ProbeController>(*pose, m_surface.get());
  m_view = std::make_unique<WireframeView>(*mesh);
  for (std::size_t k = 0; k < kDeformationModels.size(); ++k)
    if (m_settings.model == kDeformationModels[k]) m_model = static_cast<int>(k);
  m_depth_mm = float(m_settings.probe.depth_mm);
  m_focal_width_mm = float(m_settings.ultrasound.beam.focal_width_mm);
  for (std::size_t k = 0; k < std::size(kSampleCounts); ++k)
    if (m_settings.ultrasound.beam.samples == kSampleCounts[k]) m_samples_index = static_cast<int>(k);
  // The sliders start where the scene's display chain is.
  for (const DisplayStep& step : m_settings.ultrasound.display.steps()) {
    if (const auto* log = std::get_if<LogCompression>(&step)) m_range_db = float(log->dynamic_range_db);
    if (const auto* gain = std::get_if<OverallGain>(&step)) m_gain_db = float(gain->gain_db);
    if (const auto* tgc = std::get_if<TimeGainCompensation>(&step))
      m_tgc_db = float(tgc->gain_db(m_settings.probe.depth_mm));
  }
  m_gain_db += m_range_db / 2;  // the slider is relative to mid grey for a median envelope
  if (m_scripted) {
    // The scripted path as its replay images it, the same frames as --headless draws.
    ProbeController hand(*pose, m_surface.get());
    m_script = replayed_path(scripted_path(hand, m_scripted->frames, m_scripted->fps));
    m_script_times = m_script->frame_times(m_scripted->fps);
  }
  m_started = true;
  return true;
}

ProbeInput ProbeApp::keyboard_input() const {
  ProbeInput in;
  if (ImGui::GetIO().WantTextInput) return in;
  GLFWwindow* window = glfwGetCurrentContext();
  const auto down = [window](int key) { return glfwGetKey(window, key) == GLFW_PRESS ? 1.0 : 0.0; };
  in.slide_lateral = down(GLFW_KEY_RIGHT) - down(GLFW_KEY_LEFT);
  in.slide_across = down(GLFW_KEY_UP) - down(GLFW_KEY_DOWN);
  in.press = down(GLFW_KEY_W) - down(GLFW_KEY_S);
  in.rotate = down(GLFW_KEY_Q) - down(GLFW_KEY_E);
  in.tilt = down(GLFW_KEY_A) - down(GLFW_KEY_D);
  in.rock = down(GLFW_KEY_Z) - down(GLFW_KEY_C);
  in.fine = ImGui::GetIO().KeyShift;
  return in;
}

void ProbeApp::upload(const LiveFrame& f) {
  glBindTexture(GL_TEXTURE_2D, m_texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, f.width, f.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, f.rgba.data());
}

void ProbeApp::rebuild_display() {
  // The sliders' three steps replace the scene's; a log decompression before them and a grey
  // map after them stay.
  std::vector<DisplayStep> steps;
  const DisplayChain& scene_chain = m_scene.ultrasound.display;
  for (const DisplayStep& step : scene_chain.steps())
    if (std::holds_alternative<LogDecompression>(step)) steps.push_back(step);
  steps.emplace_back(TimeGainCompensation{{{0.0, 0.0}, {m_settings.probe.depth_mm, double(m_tgc_db)}}});
  steps.emplace_back(OverallGain{m_gain_db - m_range_db / 2});
  steps.emplace_back(LogCompression{m_range_db});
  for (const DisplayStep& step : scene_chain.steps())
    if (std::holds_alternative<GreyMap>(step)) steps.push_back(step);
  m_settings.ultrasound.display = DisplayChain(std::move(steps), scene_chain.background());
  ++m_settings.display_version;
  m_dirty = true;
}

void ProbeApp::image_panel() {
  ImGui::Begin("Image");
  if (m_frame) {
    const LiveFrame& f = *m_frame;
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const float fit = std::min(avail.x / float(f.width), avail.y / float(f.height));
    if (!(fit > 0.01f)) {  // the pane folded or shrunk to nothing
      ImGui::End();
      return;
    }
    const float zoom = m_scripted && fit >= 1.0f ? std::floor(fit) : fit;
    const ImVec2 size(zoom * float(f.width), zoom * float(f.height));
    const ImVec2 at = ImGui::GetCursorScreenPos();
    ImGui::InvisibleButton("image", size);
    ImGui::GetWindowDrawList()->AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(m_texture)), at,
                                         ImVec2(at.x + size.x, at.y + size.y));
    m_report.x = at.x, m_report.y = at.y;
    m_report.scale = m_scripted && fit >= 1.0f ? static_cast<int>(zoom) : 0;
    m_report.width = f.width, m_report.height = f.height;
    // The tissue follows the pointer: drag sideways to slide, up to press in; the wheel rotates.
    if (!m_scripted && m_controller) {
      const ImGuiIO& io = ImGui::GetIO();
      const double mm = f.plane.spacing[0] / double(zoom);
      if (ImGui::IsItemActive() && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0))
        m_dirty |= m_controller->drag_image(mm * io.MouseDelta.x, -mm * io.MouseDelta.y);
      if (ImGui::IsItemHovered() && io.MouseWheel != 0) {
        ProbeInput in;
        in.rotate = io.MouseWheel > 0 ? 1 : -1;
        m_dirty |= m_controller->apply(in, 0.05);
      }
    }
  } else {
    ImGui::TextWrapped("%s", m_load_error ? m_load_error->c_str() : m_worker.status().c_str());
  }
  ImGui::End();
}

void ProbeApp::view_panel() {
  ImGui::Begin("3-D view");
  if (m_frame && m_view) {
    Probe p = m_settings.probe;
    p.pose = m_frame->pose;
    const ProbeFace face = p.contact_face(0.0);
    const std::vector<Vec3> face_line{face.centre - face.half_length * face.lateral,
                                      face.centre + face.half_length * face.lateral};
    // The field of view: down the first scan line, across the deepest point, up the last, back across the face.
    std::vector<Vec3> fan;
    try {
      const ScanGeometry scan(p);
      const double last = scan.num_lines() - 1, depth = scan.max_depth();
      const auto world = [&](double line, double d) {
        const Vec2 q = scan.point_on_line(line, d);
        return Vec3(p.pose.centre + q.x() * p.pose.lateral + q.y() * p.pose.axis);
      };
      constexpr int kSteps = 24;
      for (int k = 0; k <= kSteps; ++k) fan.push_back(world(last * k / kSteps, depth));
      for (int k = kSteps; k >= 0; --k) fan.push_back(world(last * k / kSteps, 0.0));
    } catch (const std::exception&) {
      fan.clear();  // a probe the scan geometry refuses is reported by the worker
    }
    m_view->draw(m_frame->deformed, m_frame->plane, face_line, fan);
  }
  ImGui::End();
}

void ProbeApp::controls_panel() {
  ImGui::Begin("Controls");
  ImGui::TextUnformatted(
      "arrows: slide   W/S: press / lift   Q/E: rotate   A/D: tilt   Z/C: rock   shift: fine   R: "
      "reset   drag the image: slide / press   wheel on it: rotate   drag the 3-D view: orbit");
  if (!m_started) {
    ImGui::TextWrapped("%s", m_load_error ? m_load_error->c_str() : m_worker.status().c_str());
    ImGui::End();
    return;
  }
  ImGui::Columns(3, "controls", false);
  // Probe and beam: these rebuild the simulator (on the worker).
  const std::vector<std::string> presets = probe_preset_names();
  const char* preset_label = m_preset < 0 ? "(the scene's)" : presets[static_cast<std::size_t>(m_preset)].c_str();
  if (ImGui::BeginCombo("probe", preset_label)) {
    for (int k = 0; k < static_cast<int>(presets.size()); ++k)
      if (ImGui::Selectable(presets[static_cast<std::size_t>(k)].c_str(), k == m_preset)) {
        try {
          ViewOptions change;
          change.probe_preset = presets[static_cast<std::size_t>(k)];
          apply_view_options(change, m_settings);
          m_depth_mm = float(m_settings.probe.depth_mm);
          m_focal_width_mm = float(m_settings.ultrasound.beam.focal_width_mm);
          m_preset = k;
          rebuild_display();
        } catch (const std::exception& e) {
          m_message = e.what();
        }
      }
    ImGui::EndCombo();
  }
  ImGui::SliderFloat("depth (mm)", &m_depth_mm, 20, 200, "%.0f");
  if (ImGui::IsItemDeactivatedAfterEdit()) {
    m_settings.probe.depth_mm = m_depth_mm;
    ++m_settings.probe_version;
    rebuild_display();  // the TGC ramp spans the new depth
  }
  ImGui::SliderFloat("focal width (mm)", &m_focal_width_mm, 0.5f, float(m_settings.ultrasound.beam.aperture_mm),
                     "%.1f");
  const bool focal = ImGui::IsItemDeactivatedAfterEdit();
  const char* samples[] = {"1 (a plain slice)", "3", "5", "7"};
  const bool sampled = ImGui::Combo("elevational samples", &m_samples_index, samples, 4);
  if (focal || sampled) {
    m_settings.ultrasound.beam.focal_width_mm = m_focal_width_mm;
    m_settings.ultrasound.beam.samples = kSampleCounts[m_samples_index];
    ++m_settings.probe_version;
    m_dirty = true;
  }
  if (ImGui::Combo("model", &m_model, kDeformationModels.data(), static_cast<int>(kDeformationModels.size()))) {
    m_settings.model = kDeformationModels[static_cast<std::size_t>(m_model)];
    m_dirty = true;
  }
  ImGui::NextColumn();
  // Modality and display.
  int modality = m_settings.modality == Modality::Ultrasound ? 0 : 1;
  const std::string slice_label = m_worker.volume_name() + " slice";
  bool changed = false;
  if (source_kind(m_scene.source).makes_ultrasound) {
    changed |= ImGui::RadioButton("B-mode", &modality, 0);
    ImGui::SameLine();
  }
  changed |= ImGui::RadioButton(slice_label.c_str(), &modality, 1);
  if (changed) {
    m_settings.modality = modality == 0 ? Modality::Ultrasound : Modality::VolumeSlice;
    m_dirty = true;
  }
  if (m_settings.modality == Modality::Ultrasound) {
    bool display = ImGui::SliderFloat("gain (dB)", &m_gain_db, -40, 40);
    display |= ImGui::SliderFloat("dynamic range (dB)", &m_range_db, 20, 90);
    display |= ImGui::SliderFloat("TGC at full depth (dB)", &m_tgc_db, 0, 40);
    if (display) rebuild_display();
  } else {
    const std::vector<std::string> names = ct_window_preset_names();
    if (source_kind(m_scene.source).hounsfield &&
        ImGui::Combo(
            "window preset", &m_window_preset,
            [](void* data, int k, const char** out) {
              *out = (*static_cast<const std::vector<std::string>*>(data))[static_cast<std::size_t>(k)].c_str();
              return true;
            },
            const_cast<std::vector<std::string>*>(&names), static_cast<int>(names.size()))) {
      m_settings.window = ct_window_preset(names[static_cast<std::size_t>(m_window_preset)]);
      m_dirty = true;
    }
    float window = float(m_settings.window.window), level = float(m_settings.window.level);
    bool wl = ImGui::DragFloat("window", &window, 1.0f, 1.0f, 5000.0f, "%.0f");
    wl |= ImGui::DragFloat("level", &level, 1.0f, -1500.0f, 3000.0f, "%.0f");
    if (wl) {
      m_settings.window.window = std::max(1.0f, window);
      m_settings.window.level = level;
      m_dirty = true;
    }
  }
  bool overlay = ImGui::Checkbox("element ids", &m_settings.overlays.element_ids);
  ImGui::SameLine();
  overlay |= ImGui::Checkbox("mesh edges", &m_settings.overlays.mesh_edges);
  ImGui::SameLine();
  overlay |= ImGui::Checkbox("inverted", &m_settings.overlays.inverted);
  m_dirty |= overlay;
  ImGui::NextColumn();
  // Timings, recording, screenshot.
  if (m_frame) {
    const LiveFrame& f = *m_frame;
    // Medians of the last images: one frame's time jumps with each Newton solve.
    const StageMedians m = m_recent.medians();
    ImGui::Text("median of %zu: %.2f ms deformation (%s, %zu contact nodes)", m_recent.size(), 1e3 * m.deformation,
                f.model.c_str(), f.contact_nodes);
    ImGui::Text("%.2f ms slicing, %.2f ms acoustics, %.2f ms display", 1e3 * m.slicing, 1e3 * m.acoustics,
                1e3 * m.display);
    ImGui::Text("%.0f images/s, %.0f UI frames/s; frame %llu, image %llu", m_image_rate,
                double(ImGui::GetIO().Framerate), static_cast<unsigned long long>(m_report.frames_drawn),
                static_cast<unsigned long long>(m_report.images_shown));
    ImGui::Text("indentation %.1f mm%s, %lld cut elements, %lld inverted", m_controller->indentation_mm(),
                m_controller->over_surface() ? "" : " (off the body)", static_cast<long long>(f.stats.cut_elements),
                static_cast<long long>(f.stats.inverted_elements));
  }
  if (ImGui::Button(m_recording ? "stop recording" : "record path")) {
    m_recording = !m_recording;
    if (m_recording) {
      m_recorder.clear();
      m_record_start = m_now;
    } else if (!m_recorder.empty()) {
      try {
        m_recorder.write_csv("probe_path.csv");
        if (m_builtin) write_file_atomically(m_replay_scene, default_probe_scene_json());
        m_message = fmt::format(
            "wrote probe_path.csv ({} poses); replay: warpslice run {} --trajectory probe_path.csv "
            "--reach mesh --model {} (with the scene's probe and display; poses off the mesh "
            "are errors there)",
            m_recorder.size(), m_replay_scene.string(), m_settings.model);
        fmt::print("warpslice-probe: {}\n", m_message);
      } catch (const std::exception& e) {
        m_message = e.what();
      }
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("screenshot")) m_screenshot_request = true;
  const std::string status = m_worker.status();
  if (!status.empty()) ImGui::TextWrapped("%s", status.c_str());
  if (!m_message.empty()) ImGui::TextWrapped("%s", m_message.c_str());
  ImGui::Columns(1);
  ImGui::End();
}

bool ProbeApp::frame(double now_s) {
  const double dt = m_last_time < 0 ? 0.0 : std::min(0.1, now_s - m_last_time);
  m_last_time = m_now = now_s;
  if (start()) {
    if (m_scripted) {
      // Frame k of the scripted path, rendered before it is drawn.
      const auto k = static_cast<std::size_t>(m_script_frame);
      if (k < m_script_times.size()) {
        if (k == 0) m_script_start = glfwGetTime();
        if (k > 0) m_controller->apply(scripted_input(m_script_frame, m_scripted->frames), 1.0 / m_scripted->fps);
        m_worker.request(m_script->at(m_script_times[k]), m_settings, m_script_times[k]);
        if (m_scripted->wait_for_each) m_worker.wait_idle();
        ++m_script_frame;
        m_report.interface_seconds = glfwGetTime() - m_script_start;
        m_report.interface_frames = static_cast<std::uint64_t>(m_script_frame);
      } else if (!m_scripted->wait_for_each && m_report.last_sequence < m_script_times.size()) {
        m_worker.wait_idle();  // the last pose's image, then the screenshot
      }
    } else {
      GLFWwindow* window = glfwGetCurrentContext();
      if (glfwGetKey(window, GLFW_KEY_R) == GLFW_PRESS && !ImGui::GetIO().WantTextInput) {
        m_controller->reset();
        m_dirty = true;
      }
      m_dirty |= m_controller->apply(keyboard_input(), dt);
      if (m_dirty) {
        m_worker.request(m_controller->pose(), m_settings, now_s);
        m_dirty = false;
      }
      if (m_recording) m_recorder.add(now_s - m_record_start, m_controller->pose());
    }
    if (std::optional<LiveFrame> f = m_worker.take()) {
      upload(*f);
      m_report.last_sequence = f->sequence;
      ++m_report.images_shown;
      if (m_last_image_time >= 0) {
        const double rate = 1.0 / std::max(1e-6, now_s - m_last_image_time);
        m_image_rate = m_image_rate == 0 ? rate : 0.9 * m_image_rate + 0.1 * rate;
      }
      m_last_image_time = now_s;
      m_recent.add(*f);
      if (m_scripted) {
        m_scripted_timings.add(*f);
        m_report.scripted_seconds = glfwGetTime() - m_script_start;
      }
      m_frame = std::move(f);
    }
  }
  image_panel();
  view_panel();
  controls_panel();
  ++m_report.frames_drawn;
  return !(m_scripted && m_load_error);
}

}  // namespace warpslice::probe_demo
