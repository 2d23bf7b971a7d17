#include "warpslice/io/metaimage.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "binary.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/memory_budget.hpp"
#include "warpslice/io/atomic_file.hpp"

namespace warpslice {
namespace {

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

struct Header {
  std::map<std::string, std::string> fields;  // keys upper-cased
  std::map<std::string, std::string> names;   // upper-cased key -> key as the file spells it
  std::size_t data_offset = 0;                // where LOCAL data starts
};

Header parse_header(const std::string& text, const std::string& source) {
  Header h;
  std::size_t at = 0;
  while (at < text.size()) {
    const auto end = text.find('\n', at);
    const std::string line = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    at = end == std::string::npos ? text.size() : end + 1;
    if (trim(line).empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos)
      throw InputError(fmt::format("{}: not a MetaImage header line: \"{}\" (expected Key = Value)", source,
                                   trim(line).substr(0, 60)));
    const std::string key = upper(trim(line.substr(0, eq)));
    h.fields[key] = trim(line.substr(eq + 1));
    h.names[key] = trim(line.substr(0, eq));
    if (key == "ELEMENTDATAFILE") {
      h.data_offset = at;
      return h;
    }
    if (h.fields.size() > 200) break;
  }
  throw InputError(fmt::format("{}: no ElementDataFile line: not a MetaImage file, or a truncated header", source));
}

template <class T>
std::vector<T> numbers(const Header& h, const std::string& key, std::size_t count, const std::string& source) {
  const auto it = h.fields.find(key);
  if (it == h.fields.end()) return {};
  std::istringstream in(it->second);
  std::vector<T> values;
  T v;
  while (in >> v) values.push_back(v);
  if (values.size() != count || !in.eof())
    throw InputError(
        fmt::format("{}: {} must hold {} numbers, got \"{}\"", source, h.names.at(key), count, it->second));
  return values;
}

bool flag(const Header& h, const std::string& key) {
  const auto it = h.fields.find(key);
  return it != h.fields.end() && upper(it->second) == "TRUE";
}

struct ElementInfo {
  const char* name;
  int bytes;
};

const std::map<std::string, ElementInfo>& element_types() {
  static const std::map<std::string, ElementInfo> types = {{"MET_UCHAR", {"MET_UCHAR", 1}},
                                                           {"MET_SHORT", {"MET_SHORT", 2}},
                                                           {"MET_USHORT", {"MET_USHORT", 2}},
                                                           {"MET_FLOAT", {"MET_FLOAT", 4}}};
  return types;
}

template <class T>
std::vector<T> to_vector(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

const char* meta_name(MetaElementType type) {
  switch (type) {
    case MetaElementType::UInt8: return "MET_UCHAR";
    case MetaElementType::Int16: return "MET_SHORT";
    case MetaElementType::UInt16: return "MET_USHORT";
    case MetaElementType::Int32: return "MET_INT";
    case MetaElementType::Float32: return "MET_FLOAT";
    case MetaElementType::Float64: return "MET_DOUBLE";
  }
  return "MET_NONE";
}

int meta_bytes(MetaElementType type) {
  switch (type) {
    case MetaElementType::UInt8: return 1;
    case MetaElementType::Int16:
    case MetaElementType::UInt16: return 2;
    case MetaElementType::Int32:
    case MetaElementType::Float32: return 4;
    case MetaElementType::Float64: return 8;
  }
  return 1;
}

// Writes header and data: LOCAL for .mha, a .raw beside the header for .mhd.
void write_meta(const std::filesystem::path& path, const std::string& header_fields, std::string_view data,
                bool compress) {
  const std::string ext = file_extension(path);
  if (ext != ".mha" && ext != ".mhd")
    throw InputError(fmt::format("{}: MetaImage files end in .mha or .mhd", path.string()));
  std::string payload = compress ? io_detail::deflate(data) : std::string(data);
  std::string header = header_fields;
  header += fmt::format("CompressedData = {}\n", compress ? "True" : "False");
  if (compress) header += fmt::format("CompressedDataSize = {}\n", payload.size());
  if (ext == ".mha") {
    header += "ElementDataFile = LOCAL\n";
    write_file_atomically(path, header + payload);
  } else {
    std::filesystem::path raw = path;
    raw.replace_extension(compress ? ".zraw" : ".raw");
    header += fmt::format("ElementDataFile = {}\n", raw.filename().string());
    write_file_atomically(raw, payload);
    write_file_atomically(path, header);
  }
}

std::string geometry_fields(const Index3& size, const Vec3& spacing, const Vec3& origin, const Mat3& direction,
                            const char* element_type, int channels) {
  std::string h = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";
  h += fmt::format("TransformMatrix = {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n",
                   direction(0, 0), direction(1, 0), direction(2, 0), direction(0, 1), direction(1, 1), direction(2, 1),
                   direction(0, 2), direction(1, 2), direction(2, 2));
  h += fmt::format("Offset = {:.17g} {:.17g} {:.17g}\n", origin[0], origin[1], origin[2]);
  h += "CenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\n";
  h += fmt::format("ElementSpacing = {:.17g} {:.17g} {:.17g}\n", spacing[0], spacing[1], spacing[2]);
  h += fmt::format("DimSize = {} {} {}\n", size[0], size[1], size[2]);
  if (channels > 1) h += fmt::format("ElementNumberOfChannels = {}\n", channels);
  h += fmt::format("ElementType = {}\n", element_type);
  return h;
}

}  // namespace

Volume read_metaimage(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string text = read_file(path);
  const Header h = parse_header(text, source);

  const auto ndims = numbers<int>(h, "NDIMS", 1, source);
  if (ndims.empty() || (ndims[0] != 2 && ndims[0] != 3))
    throw InputError(fmt::format("{}: NDims must be 2 or 3", source));
  const std::size_t n = static_cast<std::size_t>(ndims[0]);
  const auto dims = numbers<std::int64_t>(h, "DIMSIZE", n, source);
  if (dims.empty()) throw InputError(fmt::format("{}: DimSize is missing", source));
  auto spacing = numbers<double>(h, "ELEMENTSPACING", n, source);
  if (spacing.empty()) spacing = numbers<double>(h, "ELEMENTSIZE", n, source);
  auto offset = numbers<double>(h, "OFFSET", n, source);
  if (offset.empty()) offset = numbers<double>(h, "ORIGIN", n, source);
  if (offset.empty()) offset = numbers<double>(h, "POSITION", n, source);
  auto matrix = numbers<double>(h, "TRANSFORMMATRIX", n * n, source);
  if (matrix.empty()) matrix = numbers<double>(h, "ROTATION", n * n, source);
  if (matrix.empty()) matrix = numbers<double>(h, "ORIENTATION", n * n, source);
  const auto channels = numbers<int>(h, "ELEMENTNUMBEROFCHANNELS", 1, source);
  if (!channels.empty() && channels[0] != 1)
    throw InputError(fmt::format("{}: {} channels per voxel; a reference volume has one", source, channels[0]));

  VolumeGeometry g;
  g.size = {1, 1, 1};
  for (std::size_t a = 0; a < n; ++a) {
    g.size[a] = dims[a];
    if (!spacing.empty()) g.spacing[a] = spacing[a];
    if (!offset.empty()) g.origin[a] = offset[a];
    for (std::size_t b = 0; b < n && !matrix.empty(); ++b) g.direction(b, a) = matrix[a * n + b];
  }
  g.validate(source);
  // ITK and 3D Slicer keep spacing out of the direction matrix: a column that is not a unit
  // vector is a malformed file, not a scaled geometry to guess at.
  for (int a = 0; a < 3; ++a)
    if (std::abs(g.direction.col(a).norm() - 1.0) > 1e-4)
      throw InputError(fmt::format(
          "{}: {} column {} has length {:.6g}, expected a unit vector (spacing belongs in "
          "ElementSpacing)",
          source, h.names.count("TRANSFORMMATRIX") ? h.names.at("TRANSFORMMATRIX") : "the direction matrix's", a,
          g.direction.col(a).norm()));

  const auto type_it = h.fields.find("ELEMENTTYPE");
  if (type_it == h.fields.end()) throw InputError(fmt::format("{}: ElementType is missing", source));
  const auto info = element_types().find(upper(type_it->second));
  if (info == element_types().end())
    throw InputError(
        fmt::format("{}: ElementType {} is not supported; use MET_UCHAR, MET_SHORT, MET_USHORT or "
                    "MET_FLOAT",
                    source, type_it->second));
  const std::size_t bytes = static_cast<std::size_t>(g.num_voxels()) * info->second.bytes;

  // The data: after the header (LOCAL) or in a file named relative to the header.
  const std::string data_file = h.fields.at("ELEMENTDATAFILE");
  std::string stored;
  std::string data_source = source;
  if (upper(data_file) == "LOCAL") {
    stored = text.substr(h.data_offset);
  } else if (upper(data_file) == "LIST" || data_file.find('%') != std::string::npos) {
    throw InputError(fmt::format("{}: ElementDataFile {} (file lists) is not supported", source, data_file));
  } else {
    const std::filesystem::path raw = path.parent_path() / data_file;
    data_source = raw.string();
    try {
      stored = read_file(raw);
    } catch (const IoError& e) {
      throw InputError(fmt::format("{}: ElementDataFile {} cannot be read ({})", source, data_file, e.what()));
    }
    const auto header_size = numbers<std::int64_t>(h, "HEADERSIZE", 1, source);
    if (!header_size.empty() && header_size[0] > 0) {
      if (static_cast<std::size_t>(header_size[0]) > stored.size())
        throw InputError(fmt::format("{}: HeaderSize {} exceeds the file's size", data_source, header_size[0]));
      stored.erase(0, static_cast<std::size_t>(header_size[0]));
    } else if (!header_size.empty() && header_size[0] == -1 && stored.size() >= bytes) {
      stored.erase(0, stored.size() - bytes);
    }
  }
  // What the header announces is checked against the bytes present before it is allocated.
  const bool compressed = flag(h, "COMPRESSEDDATA");
  if (compressed) {
    const auto declared = numbers<std::int64_t>(h, "COMPRESSEDDATASIZE", 1, source);
    if (!declared.empty() && (declared[0] < 0 || static_cast<std::size_t>(declared[0]) > stored.size()))
      throw InputError(fmt::format("{}: CompressedDataSize {} but {} bytes of data follow", data_source, declared[0],
                                   stored.size()));
    if (double(bytes) > io_detail::kMaxInflateRatio * double(stored.size()) + 1024.0)
      throw InputError(fmt::format("{}: {} x {} x {} {} voxels ({} bytes) cannot come from {} compressed bytes",
                                   data_source, g.size[0], g.size[1], g.size[2], info->second.name, bytes,
                                   stored.size()));
  } else if (stored.size() < bytes) {
    throw InputError(fmt::format("{}: expected {} bytes of voxel data ({} x {} x {} {}) but found {}", data_source,
                                 bytes, g.size[0], g.size[1], g.size[2], info->second.name, stored.size()));
  }
  require_memory(2.0 * double(bytes), fmt::format("{}: {} x {} x {} voxels of {}", source, g.size[0], g.size[1],
                                                  g.size[2], info->second.name));
  std::string raw(bytes, '\0');
  if (compressed) {
    if (!io_detail::inflate_exact(stored, raw.data(), bytes))
      throw InputError(
          fmt::format("{}: compressed voxel data is corrupt or does not hold {} bytes", data_source, bytes));
  } else {
    raw.assign(stored, 0, bytes);
  }
  const bool msb = flag(h, "BINARYDATABYTEORDERMSB") || flag(h, "ELEMENTBYTEORDERMSB");
  if (msb == io_detail::host_is_little_endian()) io_detail::swap_bytes(raw.data(), raw.size(), info->second.bytes);

  const std::string type = info->second.name;
  if (type == "MET_UCHAR") return Volume(g, to_vector<std::uint8_t>(raw), source);
  if (type == "MET_SHORT") return Volume(g, to_vector<std::int16_t>(raw), source);
  if (type == "MET_USHORT") return Volume(g, to_vector<std::uint16_t>(raw), source);
  std::vector<float> voxels = to_vector<float>(raw);
  for (std::size_t k = 0; k < voxels.size(); ++k)
    if (!std::isfinite(voxels[k])) throw InputError(fmt::format("{}: voxel {} is not finite", source, k));
  return Volume(g, std::move(voxels), source);
}

void write_metaimage(const std::filesystem::path& path, const Volume& volume, bool compress) {
  const VolumeGeometry& g = volume.geometry();
  std::visit(
      [&](const auto& voxels) {
        using T = typename std::decay_t<decltype(voxels)>::value_type;
        const char* type = std::is_same_v<T, std::uint8_t>    ? "MET_UCHAR"
                           : std::is_same_v<T, std::int16_t>  ? "MET_SHORT"
                           : std::is_same_v<T, std::uint16_t> ? "MET_USHORT"
                                                              : "MET_FLOAT";
        write_meta(path, geometry_fields(g.size, g.spacing, g.origin, g.direction, type, 1),
                   std::string_view(reinterpret_cast<const char*>(voxels.data()), voxels.size() * sizeof(T)), compress);
      },
      volume.voxel_data());
}

void write_metaimage_plane(const std::filesystem::path& path, const ImagePlane& plane, MetaElementType type,
                           int channels, const void* data) {
  Mat3 direction;
  direction << plane.u, plane.v, plane.normal();
  const Index3 size{plane.size[0], plane.size[1], 1};
  const Vec3 spacing(plane.spacing[0], plane.spacing[1], std::min(plane.spacing[0], plane.spacing[1]));
  const std::size_t bytes = static_cast<std::size_t>(plane.num_pixels()) * channels * meta_bytes(type);
  write_meta(path, geometry_fields(size, spacing, plane.origin, direction, meta_name(type), channels),
             std::string_view(static_cast<const char*>(data), bytes), false);
}

}  // namespace warpslice
