#pragma once
// The window never waits for a frame: a worker thread loads the scene and renders, the window
// posts the newest pose and settings and shows whatever frame finished last. A request that
// arrives while one is rendering replaces any older one still waiting, so a slow model drops
// frames instead of lagging behind the hand; a failed frame leaves the last good one and a message.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "live_renderer.hpp"

namespace warpslice::probe_demo {

class FrameWorker {
 public:
  /// Starts loading `scene` on the worker thread.
  explicit FrameWorker(Scene scene);
  ~FrameWorker();
  FrameWorker(const FrameWorker&) = delete;
  FrameWorker& operator=(const FrameWorker&) = delete;

  /// The scene is loaded: initial settings and start pose are known (else nullopt).
  std::optional<LiveSettings> initial_settings() const;
  std::optional<ProbePose> start_pose() const;
  /// The mesh once loaded (valid for the worker's life), else null.
  const Mesh* mesh() const;
  std::string volume_name() const;

  /// Asks for a frame; returns its sequence number.
  std::uint64_t request(const ProbePose& pose, const LiveSettings& settings, double time_s = 0);
  /// The newest finished frame not taken yet.
  std::optional<LiveFrame> take();
  /// What the worker is doing or what went wrong last ("" when all is well).
  std::string status() const;
  /// Loading failed for good (a bad scene file): the message says why.
  bool failed() const;
  /// Blocks until every request made so far has been rendered or has failed (scripted runs).
  void wait_idle();

 private:
  void run();

  Scene m_scene;
  mutable std::mutex m_mutex;
  std::condition_variable m_wake, m_idle;
  std::unique_ptr<LiveRenderer> m_renderer;
  std::optional<LiveSettings> m_initial;
  std::optional<ProbePose> m_start;
  struct Request {
    ProbePose pose;
    LiveSettings settings;
    double time_s;
    std::uint64_t sequence;
  };
  std::optional<Request> m_pending;
  std::optional<LiveFrame> m_done;
  std::uint64_t m_next_sequence = 1, m_finished_sequence = 0;
  std::string m_status = "loading the scene";
  bool m_failed = false, m_stop = false, m_loaded = false;
  std::thread m_thread;  // last: starts after everything above exists
};

}  // namespace warpslice::probe_demo
