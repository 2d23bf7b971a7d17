#pragma once
// Errors the library throws. Messages name the file or field, what was expected against what was
// found, and a hint; the library itself never prints or exits.
#include <stdexcept>
#include <string>
#include <string_view>

namespace warpslice {

/// Text from a file or the command line made safe to print in a message: control characters,
/// C1 controls and bytes that are not UTF-8 become \xNN (so no escape sequence reaches the
/// terminal and a NUL does not cut the message), and more than `max_bytes` are cut with "...".
std::string printable(std::string_view text, std::size_t max_bytes = 80);

/// Bad external input: a malformed file, an invalid plane, inconsistent arrays. The message is
/// made printable (see printable()) once here, so bytes a hostile file put into it can neither
/// drive the terminal nor cut the message short.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::string_view message) : std::runtime_error(printable(message, kMaxMessage)) {}
  static constexpr std::size_t kMaxMessage = 2000;
};

/// The operating system refused a read or write.
class IoError : public std::runtime_error {
 public:
  explicit IoError(std::string_view message) : std::runtime_error(printable(message, InputError::kMaxMessage)) {}
};

}  // namespace warpslice
