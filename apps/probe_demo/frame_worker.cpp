#include "frame_worker.hpp"

#include <exception>

#include <fmt/format.h>

namespace warpslice::probe_demo {
namespace {

struct Cancelled {};  // thrown through the scene's loading when the worker is stopped

}  // namespace

FrameWorker::FrameWorker(Scene scene) : m_scene(std::move(scene)), m_thread([this] { run(); }) {}

FrameWorker::~FrameWorker() {
  {
    std::lock_guard lock(m_mutex);
    m_stop = true;
  }
  m_wake.notify_all();
  m_thread.join();
}

std::optional<LiveSettings> FrameWorker::initial_settings() const {
  std::lock_guard lock(m_mutex);
  return m_initial;
}

std::optional<ProbePose> FrameWorker::start_pose() const {
  std::lock_guard lock(m_mutex);
  return m_start;
}

const Mesh* FrameWorker::mesh() const {
  std::lock_guard lock(m_mutex);
  return m_loaded ? &m_renderer->player().mesh() : nullptr;
}

std::string FrameWorker::volume_name() const {
  std::lock_guard lock(m_mutex);
  return m_loaded ? m_renderer->volume_name() : std::string{};
}

std::uint64_t FrameWorker::request(const ProbePose& pose, const LiveSettings& settings, double time_s) {
  std::uint64_t sequence;
  {
    std::lock_guard lock(m_mutex);
    sequence = m_next_sequence++;
    m_pending = Request{pose, settings, time_s, sequence};  // an older waiting request is dropped
  }
  m_wake.notify_all();
  return sequence;
}

std::optional<LiveFrame> FrameWorker::take() {
  std::lock_guard lock(m_mutex);
  std::optional<LiveFrame> frame = std::move(m_done);
  m_done.reset();
  return frame;
}

std::string FrameWorker::status() const {
  std::lock_guard lock(m_mutex);
  return m_status;
}

bool FrameWorker::failed() const {
  std::lock_guard lock(m_mutex);
  return m_failed;
}

void FrameWorker::wait_idle() {
  std::unique_lock lock(m_mutex);
  m_idle.wait(lock,
              [this] { return m_failed || (m_loaded && !m_pending && m_finished_sequence + 1 >= m_next_sequence); });
}

void FrameWorker::run() {
  try {
    auto renderer = std::make_unique<LiveRenderer>(
        m_scene,
        [this](const std::string& label, double fraction) {
          std::lock_guard lock(m_mutex);
          if (m_stop) throw Cancelled{};  // the window closed while loading
          m_status = fmt::format("{}: {:.0f} %", label, 100 * fraction);
        },
        [this](const std::string& line) {
          std::lock_guard lock(m_mutex);
          if (m_stop) throw Cancelled{};
          m_status = line;
        });
    LiveSettings initial = renderer->initial_settings();  // may take a moment: not under the lock
    ProbePose start = renderer->start_pose();
    std::lock_guard lock(m_mutex);
    m_initial = std::move(initial);
    m_start = start;
    m_renderer = std::move(renderer);
    m_loaded = true;
    m_status.clear();
  } catch (const Cancelled&) {
    return;
  } catch (const std::exception& e) {
    std::lock_guard lock(m_mutex);
    m_status = e.what();
    m_failed = true;
    m_idle.notify_all();
    return;
  } catch (...) {
    std::lock_guard lock(m_mutex);
    m_status = "unknown error while loading the scene";
    m_failed = true;
    m_idle.notify_all();
    return;
  }
  m_idle.notify_all();
  while (true) {
    Request request;
    {
      std::unique_lock lock(m_mutex);
      m_wake.wait(lock, [this] { return m_stop || m_pending.has_value(); });
      if (m_stop) return;
      request = std::move(*m_pending);
      m_pending.reset();
    }
    std::optional<LiveFrame> frame;
    std::string message;
    try {
      frame = m_renderer->render(request.pose, request.settings, request.sequence, request.time_s);
      message = frame->warning;
    } catch (const std::exception& e) {
      message = e.what();  // the last good frame stays on screen
    } catch (...) {
      message = "unknown error while rendering";
    }
    {
      std::lock_guard lock(m_mutex);
      if (frame) m_done = std::move(frame);
      m_status = message;
      m_finished_sequence = request.sequence;
    }
    m_idle.notify_all();
  }
}

}  // namespace warpslice::probe_demo
