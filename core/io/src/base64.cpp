#include <array>

#include "binary.hpp"

namespace warpslice::io_detail {
namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

constexpr std::array<int, 256> decode_table() {
  std::array<int, 256> t{};
  for (int& v : t) v = -1;
  for (int k = 0; k < 64; ++k) t[static_cast<unsigned char>(kAlphabet[k])] = k;
  return t;
}

}  // namespace

std::string base64_encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 3 <= bytes.size(); k += 3) {
    const unsigned v = (unsigned char)bytes[k] << 16 | (unsigned char)bytes[k + 1] << 8 | (unsigned char)bytes[k + 2];
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += kAlphabet[(v >> 6) & 63],
        out += kAlphabet[v & 63];
  }
  if (k + 1 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[k] << 16;
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += "==";
  } else if (k + 2 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[k] << 16 | (unsigned char)bytes[k + 1] << 8;
    out += kAlphabet[v >> 18], out += kAlphabet[(v >> 12) & 63], out += kAlphabet[(v >> 6) & 63], out += '=';
  }
  return out;
}

bool base64_decode(std::string_view text, std::string& out) {
  static constexpr auto table = decode_table();
  out.clear();
  out.reserve(text.size() / 4 * 3);
  unsigned quantum = 0;
  int have = 0;     // sextets in the current quantum
  int padding = 0;  // '=' seen in the current quantum
  for (const char c : text) {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      if (have < 2) return false;
      ++padding;
    } else {
      const int v = table[static_cast<unsigned char>(c)];
      if (v < 0 || padding > 0) return false;
      quantum = quantum << 6 | static_cast<unsigned>(v);
    }
    if (++have == 4) {
      quantum <<= 6 * padding;
      out += static_cast<char>((quantum >> 16) & 255);
      if (padding < 2) out += static_cast<char>((quantum >> 8) & 255);
      if (padding < 1) out += static_cast<char>(quantum & 255);
      quantum = 0, have = 0, padding = 0;  // a new stream may follow a padded quantum
    }
  }
  return have == 0;
}

}  // namespace warpslice::io_detail
