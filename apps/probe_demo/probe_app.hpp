#pragma once
// The probe demo's state and interface: a scene played live, the probe moved by keyboard and
// mouse, its image beside a 3-D view, display controls, timings, path recording.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scene_player.hpp"
#include "wireframe_view.hpp"

namespace warpslice::probe_demo {

class ProbeApp {
 public:
  /// Loads the scene (the demo phantom under a linear probe when `scene_file` is empty).
  explicit ProbeApp(const std::optional<std::filesystem::path>& scene_file);
  ~ProbeApp();

  /// Applies this frame's keys (GLFW key states through ImGui) and redraws the interface. Returns
  /// the texture to show (OpenGL name) after uploading a new image when there is one.
  void frame(double now_s);
  const std::string& message() const { return m_message; }

 private:
  void move_probe(double dt);
  void render();
  void upload();
  void panel();

  Scene m_scene;
  std::unique_ptr<ScenePlayer> m_player;
  std::unique_ptr<WireframeView> m_view;
  ProbePose m_pose, m_start;
  bool m_dirty = true;
  SceneFrame m_last;
  bool m_have_frame = false;
  std::string m_message;
  unsigned int m_texture = 0;
  std::vector<unsigned char> m_rgba;
  float m_gain_db = 0, m_range_db = 60, m_tgc_db = 0;
  bool m_recording = false;
  std::vector<TimedPose> m_recorded;
  double m_record_start = 0, m_now = 0, m_last_time = -1;
};

}  // namespace warpslice::probe_demo
