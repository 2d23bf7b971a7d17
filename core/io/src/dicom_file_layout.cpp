#include "dicom_file_layout.hpp"

#include <array>
#include <cstring>
#include <fstream>
#include <string_view>

#include <fmt/format.h>

namespace warpslice::io_detail {
namespace {

constexpr std::size_t kPreamble = 128;
constexpr std::size_t kMetaStart = kPreamble + 4;  // after "DICM"
// A file meta group is a few hundred bytes; a longer one is not worth reading.
constexpr std::size_t kMaxMetaBytes = std::size_t{1} << 20;
constexpr std::uint32_t kUndefinedLength = 0xffffffff;

std::string read_head(const std::filesystem::path& file, std::size_t bytes) {
  std::ifstream in(file, std::ios::binary);
  std::string head(bytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(bytes));
  head.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return head;
}

std::uint64_t size_of(const std::filesystem::path& file) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  return ec ? 0 : size;
}

std::uint32_t unsigned_at(std::string_view bytes, std::size_t at, int width, bool big_endian) {
  std::uint32_t v = 0;
  for (int b = 0; b < width; ++b) {
    const auto byte = static_cast<std::uint8_t>(bytes[at + static_cast<std::size_t>(big_endian ? b : width - 1 - b)]);
    v = (v << 8) | byte;
  }
  return v;
}

// Explicit VRs whose length takes 4 bytes after 2 reserved ones (PS3.5 7.1.2).
bool has_long_length(std::string_view vr) {
  static constexpr std::array<std::string_view, 13> kLong = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ",
                                                             "SV", "UC", "UN", "UR", "UT", "UV"};
  for (const auto v : kLong)
    if (vr == v) return true;
  return false;
}

bool is_value_representation(std::string_view vr) {
  static constexpr std::array<std::string_view, 34> kAll = {
      "AE", "AS", "AT", "CS", "DA", "DS", "DT", "FD", "FL", "IS", "LO", "LT", "OB", "OD", "OF", "OL", "OV",
      "OW", "PN", "SH", "SL", "SQ", "SS", "ST", "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV"};
  for (const auto v : kAll)
    if (vr == v) return true;
  return false;
}

}  // namespace

DicomFileStart dicom_file_start(const std::filesystem::path& file) {
  const std::string head = read_head(file, kMetaStart);
  if (head.size() == kMetaStart && head.compare(kPreamble, 4, "DICM") == 0) return DicomFileStart::Part10;
  // A raw data set starts with the tag of its first element, little endian: group 0002 or 0008.
  if (head.size() >= 8 && (head[0] == '\x02' || head[0] == '\x08') && head[1] == '\0')
    return DicomFileStart::RawDataSet;
  return DicomFileStart::NotDicom;
}

std::string file_meta_problem(const std::filesystem::path& file) {
  const std::uint64_t file_size = size_of(file);
  const std::string head = read_head(file, kMaxMetaBytes);
  // File meta elements are explicit VR little endian, whatever the data set's transfer syntax.
  std::size_t at = kMetaStart;
  while (true) {
    if (at + 8 > head.size()) {
      if (head.size() < file_size) return "its file meta group is over 1 MiB long";
      return fmt::format("the file ends at byte {} inside its file meta group, before any data set", file_size);
    }
    if (unsigned_at(head, at, 2, false) != 0x0002) return "";
    const std::string_view vr(head.data() + at + 4, 2);
    if (!is_value_representation(vr))
      return fmt::format("its file meta group is malformed (no value representation at byte {})", at + 4);
    std::uint64_t length = 0;
    std::size_t value_at = at + 8;
    if (has_long_length(vr)) {
      if (at + 12 > head.size()) return fmt::format("the file ends at byte {} inside its file meta group", file_size);
      length = unsigned_at(head, at + 8, 4, false);
      value_at = at + 12;
    } else {
      length = unsigned_at(head, at + 6, 2, false);
    }
    if (length == kUndefinedLength) return "its file meta group holds an element of undefined length";
    if (value_at + length > file_size)
      return fmt::format("the file ends at byte {} inside its file meta group (an element needs {} bytes from {})",
                         file_size, length, value_at);
    at = value_at + static_cast<std::size_t>(length);
  }
}

std::string pixel_data_problem(const std::filesystem::path& file, std::uint64_t value_offset, bool explicit_vr,
                               bool big_endian, std::uint64_t expected_bytes) {
  const std::uint64_t file_size = size_of(file);
  // Tag, then (explicit VR) OB, OW or UN and two reserved bytes, then a 4-byte length.
  const std::uint64_t header_bytes = explicit_vr ? 12 : 8;
  if (value_offset < header_bytes || value_offset > file_size) return "it has no Pixel Data";
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(value_offset - header_bytes));
  std::string header(header_bytes, '\0');
  in.read(header.data(), static_cast<std::streamsize>(header_bytes));
  if (!in || unsigned_at(header, 0, 2, big_endian) != 0x7fe0 || unsigned_at(header, 2, 2, big_endian) != 0x0010 ||
      (explicit_vr && !has_long_length(std::string_view(header.data() + 4, 2))))
    return "it has no Pixel Data";
  const std::uint64_t length = unsigned_at(header, header_bytes - 4, 4, big_endian);
  if (length == kUndefinedLength) return "";  // encapsulated: the codec checks its fragments
  if (length < expected_bytes)
    return fmt::format("its Pixel Data holds {} bytes, Rows x Columns x BitsAllocated need {}", length, expected_bytes);
  if (value_offset + length > file_size)
    return fmt::format("it is truncated: its Pixel Data needs {} bytes from byte {}, the file ends at byte {}", length,
                       value_offset, file_size);
  return "";
}

}  // namespace warpslice::io_detail
