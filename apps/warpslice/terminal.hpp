#pragma once
// Progress and notices for long work, on stderr so that stdout stays machine-readable.
#include <string>

namespace warpslice::cli {

/// Prints "label: 42%" in place on a terminal, or a few whole lines when stderr is a file.
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  void update(double fraction);

 private:
  std::string m_label;
  int m_last_percent = -1;
  bool m_tty;
  int m_exceptions;  // uncaught exceptions when constructed: more at destruction means it failed
};

/// For work with no known fraction done: "label: 12 s" in place on a terminal, a line every
/// 10 s when stderr is a file; "label: done in 12 s" at the end unless it ended by an error
/// (nothing at all for work done before the first update).
class ElapsedTime {
 public:
  explicit ElapsedTime(std::string label);
  ~ElapsedTime();
  ElapsedTime(const ElapsedTime&) = delete;
  ElapsedTime& operator=(const ElapsedTime&) = delete;
  void update(double seconds);

 private:
  std::string m_label;
  int m_last_shown = -1;
  double m_seconds = 0.0;
  bool m_tty;
  int m_exceptions;
};

void notice(const std::string& line);

}  // namespace warpslice::cli
