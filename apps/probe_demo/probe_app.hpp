#pragma once
// The probe demo's window: the live image beside a 3-D view of the deforming mesh, the probe and
// its image plane, and the controls. Frames come from a FrameWorker, so the interface stays
// responsive whatever the model costs; the probe is moved by keys and mouse through a
// ProbeController (contact-following), or by the scripted path in a scripted run.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "frame_worker.hpp"
#include "path_recorder.hpp"
#include "probe_controller.hpp"
#include "stage_timings.hpp"
#include "wireframe_view.hpp"

namespace warpslice::probe_demo {

/// A scripted run (--screenshot): the scripted path of `frames` frames at `fps`, each frame
/// rendered before it is drawn, so that the window shows exactly the headless frames.
struct ScriptedRun {
  int frames = 30;
  double fps = 30.0;
  /// false: post each frame's pose and draw on, as a live hand does (frames the worker has not
  /// reached are dropped): for timing the window, not for comparing its pixels.
  bool wait_for_each = true;
};

/// Where the image lies in the window (pixels, top-left origin) and at what integer zoom, and
/// what the counters say: for the screenshot test.
struct ImagePanelReport {
  float x = 0, y = 0;
  int scale = 1, width = 0, height = 0;
  std::uint64_t frames_drawn = 0, images_shown = 0, last_sequence = 0;
  double scripted_seconds = 0;   ///< wall time from the first scripted frame's request to the last one shown
  double interface_seconds = 0;  ///< wall time of the interface frames over the same span
  std::uint64_t interface_frames = 0;
};

class ProbeApp {
 public:
  /// `replay_scene`: the scene file to name in the replay command for a recorded path; when
  /// `builtin`, the built-in scene's JSON is written there with the recording.
  ProbeApp(Scene scene, std::filesystem::path replay_scene, bool builtin, std::optional<ScriptedRun> scripted,
           ViewOptions view = {});
  ~ProbeApp();

  /// One frame of the interface at time `now_s` (seconds). False once the scene failed to load
  /// in a scripted run (nothing to show).
  bool frame(double now_s);
  /// The scene failed to load: why (also printed on the terminal).
  std::optional<std::string> load_error() const;
  const ImagePanelReport& report() const { return m_report; }
  /// The stage times of the scripted frames shown so far.
  const StageTimings& scripted_timings() const { return m_scripted_timings; }
  /// Frames of the scripted path rendered so far.
  int scripted_frames_done() const { return m_script_frame; }
  /// Set when the user pressed the screenshot button; cleared by the call.
  bool take_screenshot_request();

 private:
  bool start();  // once the worker has loaded the scene
  ProbeInput keyboard_input() const;
  void upload(const LiveFrame& frame);
  void image_panel();
  void view_panel();
  void controls_panel();
  void rebuild_display();

  Scene m_scene;
  std::filesystem::path m_replay_scene;
  bool m_builtin;
  std::optional<ScriptedRun> m_scripted;
  ViewOptions m_view_options;
  FrameWorker m_worker;
  bool m_started = false;
  std::unique_ptr<SurfaceFollower> m_surface;
  std::unique_ptr<ProbeController> m_controller;
  std::unique_ptr<WireframeView> m_view;
  LiveSettings m_settings;
  std::optional<LiveFrame> m_frame;  // the one on screen
  bool m_dirty = true;
  unsigned int m_texture = 0;
  std::string m_message;
  // Controls.
  int m_preset = -1, m_model = 0, m_window_preset = 0, m_samples_index = 1;
  float m_gain_db = 0, m_range_db = 60, m_tgc_db = 0, m_depth_mm = 60, m_focal_width_mm = 2;
  // Recording.
  bool m_recording = false;
  PathRecorder m_recorder{1.0 / 30.0};
  double m_record_start = 0, m_now = 0, m_last_time = -1;
  // Rates.
  double m_image_rate = 0, m_last_image_time = -1;
  StageTimings m_recent{30};  // the readout's: the last images'
  StageTimings m_scripted_timings;
  ImagePanelReport m_report;
  bool m_screenshot_request = false;
  int m_script_frame = 0;
  std::optional<ProbeTrajectory> m_script;
  std::vector<double> m_script_times;
  double m_script_start = -1;
  std::optional<std::string> m_load_error;
};

}  // namespace warpslice::probe_demo
