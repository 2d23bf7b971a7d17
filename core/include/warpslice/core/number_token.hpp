#pragma once
// One rule for a number written as text, wherever one is read (the token-based mesh readers, the
// text surface formats' coordinates, command-line options): the whole token is a number as strtod
// reads it in the C locale, "nan" and "inf" included (VTK writes them so), so that a reader can
// tell a token that is no number ("1.5x") from a value that is not finite, and say which.
#include <cerrno>
#include <cstdlib>
#include <optional>
#include <string>

namespace warpslice {

/// The token's value, or nothing when the token is not wholly one number. An overflow reads as
/// +-inf and an underflow as 0 or a denormal, as strtod gives them.
inline std::optional<double> number_token(const std::string& token) {
  if (token.empty()) return std::nullopt;
  char* end = nullptr;
  const int saved = errno;
  const double v = std::strtod(token.c_str(), &end);
  errno = saved;
  if (end != token.c_str() + token.size()) return std::nullopt;
  return v;
}

}  // namespace warpslice
