#include <zlib.h>

#include "binary.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice::io_detail {

bool inflate_exact(std::string_view compressed, char* out, std::size_t out_bytes) {
  z_stream stream{};
  if (inflateInit(&stream) != Z_OK) return false;
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data()));
  stream.avail_in = static_cast<uInt>(compressed.size());
  stream.next_out = reinterpret_cast<Bytef*>(out);
  stream.avail_out = static_cast<uInt>(out_bytes);
  const int status = inflate(&stream, Z_FINISH);
  const bool complete = status == Z_STREAM_END && stream.total_out == out_bytes;
  inflateEnd(&stream);
  return complete;
}

std::string deflate(std::string_view raw) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string out(size, '\0');
  if (compress(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
               static_cast<uLong>(raw.size())) != Z_OK)
    throw IoError("zlib: compression failed");
  out.resize(size);
  return out;
}

}  // namespace warpslice::io_detail
