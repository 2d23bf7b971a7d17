#pragma once
// Private helpers for the binary file formats: byte order and zlib.
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace warpslice::io_detail {

/// Reverses the bytes of every `width`-byte word in [data, data + bytes).
inline void swap_bytes(char* data, std::size_t bytes, int width) {
  if (width <= 1) return;
  for (std::size_t at = 0; at + width <= bytes; at += width)
    for (int k = 0; k < width / 2; ++k) std::swap(data[at + k], data[at + width - 1 - k]);
}

inline bool host_is_little_endian() { return std::endian::native == std::endian::little; }

/// Whether a value read as a number is a whole number in [lo, hi] (cell types, node ids and
/// offsets are stored as numbers, and 266.0 or 3.5 must not be narrowed to a valid one).
inline bool is_whole_in(double v, double lo, double hi) {
  return v >= lo && v <= hi && v == static_cast<double>(static_cast<std::int64_t>(v));
}

/// zlib's largest expansion is 1032:1; a header that claims more than this of its compressed
/// bytes is lying, and is refused before anything is allocated for it.
inline constexpr double kMaxInflateRatio = 1032.0;

/// Inflates a zlib stream of known uncompressed size; returns false if it is corrupt or the size differs.
bool inflate_exact(std::string_view compressed, char* out, std::size_t out_bytes);
/// Deflates with zlib's default level.
std::string deflate(std::string_view raw);

}  // namespace warpslice::io_detail

namespace warpslice::io_detail {

std::string base64_encode(std::string_view bytes);
/// Decodes base64, skipping white space and accepting several padded streams one after another
/// (VTK encodes a header and its data separately). Returns false on a character outside base64.
bool base64_decode(std::string_view text, std::string& out);

}  // namespace warpslice::io_detail
