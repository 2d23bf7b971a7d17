#include "terminal.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <exception>

namespace warpslice::cli {

Progress::Progress(std::string label)
    : m_label(std::move(label)), m_tty(::isatty(STDERR_FILENO) != 0), m_exceptions(std::uncaught_exceptions()) {
  update(0.0);
}

Progress::~Progress() {
  // Work that ended by an error is not reported as complete: the error line follows instead.
  if (std::uncaught_exceptions() > m_exceptions) {
    if (m_tty && m_last_percent < 100) std::fputc('\n', stderr);
    return;
  }
  if (m_last_percent < 100) update(1.0);
}

void Progress::update(double fraction) {
  const int percent = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0);
  // Off a terminal, print only every quarter so logs stay short.
  const int step = m_tty ? 1 : 25;
  if (percent / step == m_last_percent / step && m_last_percent >= 0) return;
  m_last_percent = percent;
  std::fprintf(stderr, m_tty ? "\r%s: %3d%%%s" : "%s: %d%%%s", m_label.c_str(), percent,
               m_tty ? (percent >= 100 ? "\n" : "") : "\n");
  std::fflush(stderr);
}

ElapsedTime::ElapsedTime(std::string label)
    : m_label(std::move(label)), m_tty(::isatty(STDERR_FILENO) != 0), m_exceptions(std::uncaught_exceptions()) {}

ElapsedTime::~ElapsedTime() {
  if (m_last_shown < 0) return;  // too quick to have shown anything
  if (std::uncaught_exceptions() > m_exceptions) {
    if (m_tty) std::fputc('\n', stderr);
    return;
  }
  std::fprintf(stderr, m_tty ? "\r%s: done in %.1f s\n" : "%s: done in %.1f s\n", m_label.c_str(), m_seconds);
}

void ElapsedTime::update(double seconds) {
  m_seconds = seconds;
  const int shown = static_cast<int>(seconds);
  const int step = m_tty ? 1 : 10;
  if (shown / step == m_last_shown / step && m_last_shown >= 0) return;
  m_last_shown = shown;
  std::fprintf(stderr, m_tty ? "\r%s: %d s" : "%s: %d s\n", m_label.c_str(), shown);
  std::fflush(stderr);
}

void notice(const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }

}  // namespace warpslice::cli
