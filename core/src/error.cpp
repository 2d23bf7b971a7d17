#include "warpslice/core/error.hpp"

#include <fmt/format.h>

namespace warpslice {
namespace {

// Length of the well-formed UTF-8 sequence at `at` (1-4), or 0 if the bytes there are not one.
std::size_t utf8_length(std::string_view s, std::size_t at, char32_t& code) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[at + k]); };
  const unsigned char lead = byte(0);
  std::size_t n = lead >= 0xf0 && lead <= 0xf4 ? 4 : lead >= 0xe0 ? 3 : lead >= 0xc2 ? 2 : 0;
  if (lead >= 0xf5 || n == 0 || at + n > s.size()) return 0;
  code = lead & (0x7f >> n);
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(k) & 0xc0) != 0x80) return 0;
    code = (code << 6) | (byte(k) & 0x3f);
  }
  const char32_t least[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < least[n] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return 0;
  return n;
}

}  // namespace

std::string printable(std::string_view text, std::size_t max_bytes) {
  std::string out;
  std::size_t at = 0;
  while (at < text.size()) {
    if (out.size() >= max_bytes) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[at]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
      ++at;
      continue;
    }
    char32_t code = 0;
    const std::size_t n = c >= 0x80 ? utf8_length(text, at, code) : 0;
    if (n > 0 && !(code >= 0x80 && code <= 0x9f)) {
      out.append(text.substr(at, n));
      at += n;
      continue;
    }
    out += c == '\t' ? std::string("\\t") : fmt::format("\\x{:02x}", c);
    ++at;
  }
  return out;
}

}  // namespace warpslice
