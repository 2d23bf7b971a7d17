#include "probe_app.hpp"

#include <cmath>

#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <fmt/format.h>
#include <imgui.h>

#include "warpslice/core/error.hpp"
#include "warpslice/modalities/probe_trajectory.hpp"

namespace warpslice::probe_demo {
namespace {

// The demo phantom under the paper's linear probe, resting on its top.
const char* const kDefaultScene = R"({"mesh": {"demo_phantom": {}},
  "source": {"demo_phantom": {"spacing_mm": 0.4}}, "model": {"type": "condensed-linear"},
  "probe": {"preset": "linear-38", "depth_mm": 70, "spacing_mm": 0.2},
  "trajectory": {"fps": 1, "keys": [{"t": 0, "centre": [30, 45, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
  "ultrasound": {"beam": {"focus_depth_mm": 30, "focal_width_mm": 1.5, "samples": 3}},
  "display": {"tgc": [[0, 0], [70, 6]], "dynamic_range_db": 50}})";

Vec3 rotated(const Vec3& v, const Vec3& axis, double angle) { return Eigen::AngleAxisd(angle, axis.normalized()) * v; }

}  // namespace

ProbeApp::ProbeApp(const std::optional<std::filesystem::path>& scene_file)
    : m_scene(scene_file ? read_scene_file(*scene_file) : parse_scene_json(kDefaultScene, "built-in phantom scene")) {
  m_player = std::make_unique<ScenePlayer>(m_scene, std::function<void(const std::string&, double)>{},
                                           [](const std::string& line) { fmt::print(stderr, "probe: {}\n", line); });
  m_view = std::make_unique<WireframeView>(m_player->mesh());
  m_start = m_pose = m_scene.trajectory.at(m_scene.trajectory.start_time());
  // The sliders start where the scene's display chain is.
  for (const DisplayStep& step : m_scene.ultrasound.display.steps()) {
    if (const auto* log = std::get_if<LogCompression>(&step)) m_range_db = float(log->dynamic_range_db);
    if (const auto* gain = std::get_if<OverallGain>(&step)) m_gain_db = float(gain->gain_db);
    if (const auto* tgc = std::get_if<TimeGainCompensation>(&step)) m_tgc_db = float(tgc->gain_db(m_scene.probe.depth_mm));
  }
  m_gain_db += m_range_db / 2;  // the slider is relative to mid grey for a median envelope
  glGenTextures(1, &m_texture);
  glBindTexture(GL_TEXTURE_2D, m_texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
}

ProbeApp::~ProbeApp() { glDeleteTextures(1, &m_texture); }

void ProbeApp::move_probe(double dt) {
  // mm and radians per second; shift for finer steps.
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  const double speed = (io.KeyShift ? 3.0 : 15.0) * dt, turn = (io.KeyShift ? 0.1 : 0.5) * dt;
  ProbePose p = m_pose;
  const Vec3 across = p.lateral.cross(p.axis);
  GLFWwindow* window = glfwGetCurrentContext();
  const auto down = [window](int key) { return glfwGetKey(window, key) == GLFW_PRESS; };
  if (down(GLFW_KEY_LEFT)) p.centre -= speed * p.lateral;
  if (down(GLFW_KEY_RIGHT)) p.centre += speed * p.lateral;
  if (down(GLFW_KEY_UP)) p.centre += speed * across;
  if (down(GLFW_KEY_DOWN)) p.centre -= speed * across;
  if (down(GLFW_KEY_W)) p.centre += speed * p.axis;  // press in
  if (down(GLFW_KEY_S)) p.centre -= speed * p.axis;  // lift off
  if (down(GLFW_KEY_Q) || down(GLFW_KEY_E)) {        // rotate about the beam
    const double a = down(GLFW_KEY_Q) ? turn : -turn;
    p.lateral = rotated(p.lateral, p.axis, a);
  }
  if (down(GLFW_KEY_A) || down(GLFW_KEY_D)) {  // tilt across the array
    const double a = down(GLFW_KEY_A) ? turn : -turn;
    p.axis = rotated(p.axis, p.lateral, a);
  }
  if (down(GLFW_KEY_R)) p = m_start;
  if (!p.centre.isApprox(m_pose.centre) || !p.axis.isApprox(m_pose.axis) || !p.lateral.isApprox(m_pose.lateral)) {
    // Keep the frame exactly orthonormal after many small turns.
    p.axis.normalize();
    p.lateral = (p.lateral - p.lateral.dot(p.axis) * p.axis).normalized();
    m_pose = p;
    m_dirty = true;
  }
}

void ProbeApp::render() {
  try {
    m_last = m_player->render_pose(m_pose, m_now);
    m_have_frame = true;
    m_message.clear();
    upload();
  } catch (const std::exception& e) {
    m_message = e.what();  // the last good frame stays
    fmt::print(stderr, "probe: {}\n", e.what());
  }
  m_dirty = false;
}

void ProbeApp::upload() {
  const UltrasoundFrame& f = *m_last.image;
  const auto n = f.grey.size();
  m_rgba.resize(4 * n);
  for (std::size_t p = 0; p < n; ++p) {
    const unsigned char g = f.grey[p];
    m_rgba[4 * p] = m_rgba[4 * p + 1] = m_rgba[4 * p + 2] = g;
    m_rgba[4 * p + 3] = 255;
  }
  glBindTexture(GL_TEXTURE_2D, m_texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, static_cast<int>(f.plane.size[0]), static_cast<int>(f.plane.size[1]), 0, GL_RGBA,
               GL_UNSIGNED_BYTE, m_rgba.data());
}

void ProbeApp::panel() {
  ImGui::Begin("Controls");
  ImGui::TextUnformatted("arrows: slide   W/S: press / lift   Q/E: rotate   A/D: tilt   R: reset   shift: fine");
  bool display = ImGui::SliderFloat("gain (dB)", &m_gain_db, -40, 20);
  display |= ImGui::SliderFloat("dynamic range (dB)", &m_range_db, 20, 90);
  display |= ImGui::SliderFloat("TGC at full depth (dB)", &m_tgc_db, 0, 40);
  if (display) {
    m_player->set_display(DisplayChain({TimeGainCompensation{{{0.0, 0.0}, {m_scene.probe.depth_mm, double(m_tgc_db)}}},
                                        OverallGain{m_gain_db - m_range_db / 2}, LogCompression{m_range_db}},
                                       m_scene.ultrasound.display.background()));
    m_dirty = true;
  }
  if (m_have_frame) {
    const UltrasoundFrame& f = *m_last.image;
    ImGui::Text("frame: %.2f ms deformation (%zu contact nodes), %.2f ms slicing, %.2f ms acoustics, %.2f ms display",
                1e3 * m_last.deform_seconds, m_last.contact_nodes, 1e3 * f.slice_seconds, 1e3 * f.acoustic_seconds,
                1e3 * f.display_seconds);
    ImGui::Text("probe at (%.1f, %.1f, %.1f) mm, %lld cut elements, %lld inverted", m_pose.centre.x(), m_pose.centre.y(),
                m_pose.centre.z(), static_cast<long long>(f.stats.cut_elements), static_cast<long long>(f.stats.inverted_elements));
  }
  if (ImGui::Button(m_recording ? "stop recording" : "record path")) {
    m_recording = !m_recording;
    if (m_recording) m_recorded.clear(), m_record_start = m_now;
    else if (m_recorded.size() >= 1) {
      try {
        write_tracked_poses_csv("probe_path.csv", ProbeTrajectory(m_recorded, "recorded path"));
        m_message = fmt::format("wrote probe_path.csv ({} poses): replay it with a scene's \"trajectory\": {{\"csv\": ...}}",
                                m_recorded.size());
      } catch (const std::exception& e) {
        m_message = e.what();
      }
    }
  }
  if (!m_message.empty()) ImGui::TextWrapped("%s", m_message.c_str());
  ImGui::End();
}

void ProbeApp::frame(double now_s) {
  const double dt = m_last_time < 0 ? 0.0 : std::min(0.1, now_s - m_last_time);
  m_last_time = m_now = now_s;
  move_probe(dt);
  if (m_dirty) render();
  if (m_recording && (m_recorded.empty() || now_s - m_record_start > m_recorded.back().time_s + 0.04))
    m_recorded.push_back({now_s - m_record_start, m_pose});
  panel();
  if (m_have_frame) {
    const UltrasoundFrame& f = *m_last.image;
    ImGui::Begin("Image");
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const float scale = std::min(avail.x / float(f.plane.size[0]), avail.y / float(f.plane.size[1]));
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(m_texture)),
                 ImVec2(scale * float(f.plane.size[0]), scale * float(f.plane.size[1])));
    ImGui::End();
    ImGui::Begin("3-D view");
    const ProbeFace face = [&] {
      Probe p = m_scene.probe;
      p.pose = m_pose;
      return p.contact_face(0.0);
    }();
    const std::vector<Vec3> face_line{face.centre - face.half_length * face.lateral, face.centre + face.half_length * face.lateral};
    m_view->draw(m_player->deformed_nodes(), f.plane, face_line);
    ImGui::End();
  }
}

}  // namespace warpslice::probe_demo
