#pragma once
// Errors the library throws. Messages name the file or field, what was expected against what was
// found, and a hint; the library itself never prints or exits.
#include <stdexcept>
#include <string>

namespace warpslice {

/// Bad external input: a malformed file, an invalid plane, inconsistent arrays.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The operating system refused a read or write.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace warpslice
