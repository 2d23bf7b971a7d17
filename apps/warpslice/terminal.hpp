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

void notice(const std::string& line);

}  // namespace warpslice::cli
