#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <tinyxml2.h>

#include "binary.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/memory_budget.hpp"
#include "warpslice/core/number_token.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/vtk_unstructured_grid.hpp"

namespace warpslice {
namespace {

using tinyxml2::XMLElement;

struct ScalarType {
  const char* name;
  int bytes;
};

int scalar_bytes(const std::string& type, const std::string& where) {
  static const std::pair<const char*, int> types[] = {{"Int8", 1},    {"UInt8", 1},  {"Int16", 2}, {"UInt16", 2},
                                                      {"Int32", 4},   {"UInt32", 4}, {"Int64", 8}, {"UInt64", 8},
                                                      {"Float32", 4}, {"Float64", 8}};
  for (const auto& [name, bytes] : types)
    if (type == name) return bytes;
  throw InputError(fmt::format("{}: unsupported DataArray type \"{}\"", where, type));
}

double scalar_value(const std::string& type, const char* p) {
  auto get = [p]<class T>(T) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return static_cast<double>(v);
  };
  if (type == "Int8") return get(std::int8_t{});
  if (type == "UInt8") return get(std::uint8_t{});
  if (type == "Int16") return get(std::int16_t{});
  if (type == "UInt16") return get(std::uint16_t{});
  if (type == "Int32") return get(std::int32_t{});
  if (type == "UInt32") return get(std::uint32_t{});
  if (type == "Int64") return get(std::int64_t{});
  if (type == "UInt64") return get(std::uint64_t{});
  if (type == "Float32") return get(float{});
  return get(double{});
}

struct FileContext {
  std::string source;
  bool big_endian = false;
  int header_bytes = 4;
  bool compressed = false;
  std::string appended;  // raw bytes (or base64 text) after the '_' marker
  bool appended_base64 = false;
  std::vector<std::size_t> appended_offsets;  // sorted, to bound base64 blocks
};

std::uint64_t header_word(const FileContext& ctx, const char* p) {
  char word[8];
  std::memcpy(word, p, ctx.header_bytes);
  if (ctx.big_endian == io_detail::host_is_little_endian())
    io_detail::swap_bytes(word, ctx.header_bytes, ctx.header_bytes);
  if (ctx.header_bytes == 4) {
    std::uint32_t v;
    std::memcpy(&v, word, 4);
    return v;
  }
  std::uint64_t v;
  std::memcpy(&v, word, 8);
  return v;
}

// Decodes a binary block ([header][data], compressed or not) that starts at `bytes` and returns
// the raw data bytes.
std::string unpack_block(const FileContext& ctx, std::string_view bytes, const std::string& where) {
  // Sizes come from the file: each is checked against the bytes present before it is allocated.
  const std::size_t h = static_cast<std::size_t>(ctx.header_bytes);
  if (!ctx.compressed) {
    if (bytes.size() < h) throw InputError(fmt::format("{}: binary data is shorter than its header", where));
    const std::uint64_t n = header_word(ctx, bytes.data());
    if (n > bytes.size() - h)
      throw InputError(fmt::format("{}: header announces {} bytes but {} follow", where, n, bytes.size() - h));
    return std::string(bytes.substr(h, n));
  }
  if (bytes.size() < 3 * h) throw InputError(fmt::format("{}: compressed data is shorter than its header", where));
  const std::uint64_t blocks = header_word(ctx, bytes.data());
  const std::uint64_t block_size = header_word(ctx, bytes.data() + h);
  const std::uint64_t last_size = header_word(ctx, bytes.data() + 2 * h);
  if (blocks > (bytes.size() - 3 * h) / h)
    throw InputError(fmt::format("{}: compressed header announces {} blocks, more than the data holds", where, blocks));
  if (blocks > 0 && (last_size > block_size || block_size > (std::uint64_t{1} << 40)))
    throw InputError(fmt::format("{}: compressed header announces blocks of {} bytes and a last block of {}", where,
                                 block_size, last_size));
  const double total_double =
      blocks == 0 ? 0.0 : double(blocks - 1) * double(block_size) + double(last_size == 0 ? block_size : last_size);
  double compressed_bytes = 0.0;
  for (std::uint64_t b = 0; b < blocks; ++b) compressed_bytes += double(header_word(ctx, bytes.data() + (3 + b) * h));
  if (compressed_bytes > double(bytes.size() - (3 + blocks) * h))
    throw InputError(fmt::format("{}: compressed blocks of {:.0f} bytes in all, but {} bytes follow the header", where,
                                 compressed_bytes, bytes.size() - (3 + blocks) * h));
  if (total_double > io_detail::kMaxInflateRatio * compressed_bytes + 64.0 * double(blocks))
    throw InputError(
        fmt::format("{}: compressed header announces {:.0f} bytes from {:.0f} compressed, more than zlib "
                    "can expand to",
                    where, total_double, compressed_bytes));
  require_memory(total_double, fmt::format("{}: {:.0f} bytes uncompressed", where, total_double));
  const auto total = static_cast<std::uint64_t>(total_double);
  std::string out(static_cast<std::size_t>(total), '\0');
  std::size_t in_at = (3 + static_cast<std::size_t>(blocks)) * h;
  std::size_t out_at = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const std::uint64_t csize = header_word(ctx, bytes.data() + (3 + b) * h);
    const std::size_t usize = static_cast<std::size_t>(b + 1 == blocks && last_size != 0 ? last_size : block_size);
    if (csize > bytes.size() - in_at)
      throw InputError(fmt::format("{}: compressed block {} runs past the end of the data", where, b));
    if (!io_detail::inflate_exact(bytes.substr(in_at, csize), out.data() + out_at, usize))
      throw InputError(fmt::format("{}: compressed block {} is corrupt", where, b));
    in_at += csize, out_at += usize;
  }
  return out;
}

struct ArrayInfo {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

ArrayInfo read_data_array(const FileContext& ctx, const XMLElement& e, std::size_t tuples, const std::string& owner) {
  ArrayInfo a;
  a.name = e.Attribute("Name") ? e.Attribute("Name") : "";
  const std::string where = fmt::format("{}: {} DataArray \"{}\"", ctx.source, owner, a.name);
  a.components = e.IntAttribute("NumberOfComponents", 1);
  if (a.components < 1 || a.components > 64) throw InputError(fmt::format("{}: bad NumberOfComponents", where));
  const std::string type = e.Attribute("type") ? e.Attribute("type") : "";
  const int width = scalar_bytes(type, where);
  const std::string format = e.Attribute("format") ? e.Attribute("format") : "ascii";
  const std::size_t count = tuples * static_cast<std::size_t>(a.components);

  if (format == "ascii") {
    const char* text = e.GetText() ? e.GetText() : "";
    // Each value takes at least one character and one separator.
    if (double(count) > 0.5 * double(std::strlen(text)) + 1.0)
      throw InputError(fmt::format("{}: expected {} values but the text holds at most {}", where, count,
                                   (std::strlen(text) + 1) / 2));
    a.values.reserve(count);
    std::istringstream in(text);
    std::string token;
    while (a.values.size() < count && in >> token) {
      const std::optional<double> v = number_token(token);
      if (!v)
        throw InputError(
            fmt::format("{}: value {} is \"{}\", not a number", where, a.values.size(), printable(token, 20)));
      a.values.push_back(*v);
    }
    if (a.values.size() != count)
      throw InputError(fmt::format("{}: expected {} values but the text holds {}", where, count, a.values.size()));
    if (in >> token)
      throw InputError(fmt::format("{}: unexpected text \"{}\" after {} values", where, printable(token, 20), count));
    return a;
  }
  std::string raw;
  if (format == "binary") {
    std::string decoded;
    if (!io_detail::base64_decode(e.GetText() ? e.GetText() : "", decoded))
      throw InputError(fmt::format("{}: invalid base64 data", where));
    raw = unpack_block(ctx, decoded, where);
  } else if (format == "appended") {
    const std::int64_t offset = e.Int64Attribute("offset", -1);
    if (offset < 0 || static_cast<std::size_t>(offset) > ctx.appended.size())
      throw InputError(fmt::format("{}: appended offset {} lies outside the appended data", where, offset));
    if (ctx.appended_base64) {
      const auto next =
          std::upper_bound(ctx.appended_offsets.begin(), ctx.appended_offsets.end(), static_cast<std::size_t>(offset));
      const std::size_t end = next == ctx.appended_offsets.end() ? ctx.appended.size() : *next;
      std::string decoded;
      if (!io_detail::base64_decode(std::string_view(ctx.appended).substr(offset, end - offset), decoded))
        throw InputError(fmt::format("{}: invalid base64 in the appended data", where));
      raw = unpack_block(ctx, decoded, where);
    } else {
      raw = unpack_block(ctx, std::string_view(ctx.appended).substr(offset), where);
    }
  } else {
    throw InputError(fmt::format("{}: unknown format \"{}\" (expected ascii, binary or appended)", where, format));
  }
  if (raw.size() < count * width)
    throw InputError(fmt::format("{}: expected {} values ({} bytes) but the data holds {} bytes", where, count,
                                 count * width, raw.size()));
  if (ctx.big_endian == io_detail::host_is_little_endian()) io_detail::swap_bytes(raw.data(), count * width, width);
  require_memory(double(count) * 8.0, fmt::format("{}: {} values", where, count));
  a.values.reserve(count);
  for (std::size_t k = 0; k < count; ++k) a.values.push_back(scalar_value(type, raw.data() + k * width));
  return a;
}

const XMLElement* child(const XMLElement& parent, const char* name, const std::string& source, bool required = true) {
  const XMLElement* c = parent.FirstChildElement(name);
  if (!c && required) throw InputError(fmt::format("{}: <{}> is missing inside <{}>", source, name, parent.Name()));
  return c;
}

std::int64_t count_attribute(const XMLElement& e, const char* name, const std::string& source) {
  const std::int64_t v = e.Int64Attribute(name, -1);
  if (v < 0 || v > (std::int64_t{1} << 31))
    throw InputError(fmt::format("{}: <{}> needs a valid {} attribute", source, e.Name(), name));
  return v;
}

void read_data_section(const FileContext& ctx, const XMLElement* section, std::size_t tuples,
                       std::map<std::string, DataArray>& out, const char* owner, std::size_t first_tuple,
                       std::size_t total_tuples) {
  if (!section) return;
  for (const XMLElement* e = section->FirstChildElement("DataArray"); e; e = e->NextSiblingElement("DataArray")) {
    ArrayInfo a = read_data_array(ctx, *e, tuples, owner);
    DataArray& d = out[a.name];
    if (d.values.empty()) {
      d.components = a.components;
      d.values.assign(total_tuples * a.components, std::numeric_limits<double>::quiet_NaN());
    } else if (d.components != a.components) {
      throw InputError(
          fmt::format("{}: {} array \"{}\" changes its component count between pieces", ctx.source, owner, a.name));
    }
    std::copy(a.values.begin(), a.values.end(), d.values.begin() + first_tuple * a.components);
  }
}

}  // namespace

UnstructuredGrid read_vtu(const std::filesystem::path& path) {
  FileContext ctx;
  ctx.source = path.string();
  std::string text = read_file(path);

  // Appended raw data is not XML: cut it out before parsing.
  const auto appended_tag = text.find("<AppendedData");
  if (appended_tag != std::string::npos) {
    const auto tag_end = text.find('>', appended_tag);
    const auto underscore = tag_end == std::string::npos ? std::string::npos : text.find('_', tag_end);
    const auto closing = text.rfind("</AppendedData>");
    if (underscore == std::string::npos || closing == std::string::npos || closing < underscore)
      throw InputError(fmt::format("{}: <AppendedData> has no '_' marker or no closing tag", ctx.source));
    const std::string tag = text.substr(appended_tag, tag_end - appended_tag);
    ctx.appended_base64 = tag.find("base64") != std::string::npos;
    ctx.appended = text.substr(underscore + 1, closing - underscore - 1);
    // White space before the closing tag is harmless: every block's size comes from its header.
    text.erase(tag_end + 1, closing - tag_end - 1);
  }
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
    throw InputError(fmt::format("{}: not valid XML: {}", ctx.source, doc.ErrorStr()));
  const XMLElement* root = doc.FirstChildElement("VTKFile");
  if (!root) throw InputError(fmt::format("{}: no <VTKFile> element: not a VTK XML file", ctx.source));
  const std::string type = root->Attribute("type") ? root->Attribute("type") : "";
  if (type != "UnstructuredGrid")
    throw InputError(fmt::format("{}: VTKFile type is \"{}\", expected \"UnstructuredGrid\"", ctx.source, type));
  const std::string order = root->Attribute("byte_order") ? root->Attribute("byte_order") : "LittleEndian";
  ctx.big_endian = order == "BigEndian";
  const std::string header = root->Attribute("header_type") ? root->Attribute("header_type") : "UInt32";
  if (header != "UInt32" && header != "UInt64")
    throw InputError(fmt::format("{}: header_type \"{}\" is not UInt32 or UInt64", ctx.source, header));
  ctx.header_bytes = header == "UInt64" ? 8 : 4;
  if (const char* compressor = root->Attribute("compressor")) {
    if (std::string(compressor) != "vtkZLibDataCompressor")
      throw InputError(
          fmt::format("{}: compressor {} is not supported (only vtkZLibDataCompressor)", ctx.source, compressor));
    ctx.compressed = true;
  }
  const XMLElement* grid_element = child(*root, "UnstructuredGrid", ctx.source);

  // Collect appended offsets first, so base64 blocks can be bounded.
  for (const XMLElement* piece = grid_element->FirstChildElement("Piece"); piece;
       piece = piece->NextSiblingElement("Piece"))
    for (const char* section : {"Points", "Cells", "PointData", "CellData"})
      if (const XMLElement* s = piece->FirstChildElement(section))
        for (const XMLElement* e = s->FirstChildElement("DataArray"); e; e = e->NextSiblingElement("DataArray"))
          if (e->Int64Attribute("offset", -1) >= 0) ctx.appended_offsets.push_back(e->Int64Attribute("offset"));
  std::sort(ctx.appended_offsets.begin(), ctx.appended_offsets.end());

  // Total sizes over all pieces, then each piece's arrays into place.
  std::size_t total_points = 0, total_cells = 0;
  for (const XMLElement* piece = grid_element->FirstChildElement("Piece"); piece;
       piece = piece->NextSiblingElement("Piece")) {
    total_points += static_cast<std::size_t>(count_attribute(*piece, "NumberOfPoints", ctx.source));
    total_cells += static_cast<std::size_t>(count_attribute(*piece, "NumberOfCells", ctx.source));
  }
  if (!grid_element->FirstChildElement("Piece"))
    throw InputError(fmt::format("{}: <UnstructuredGrid> has no <Piece>", ctx.source));
  // Point and cell data are placed into arrays of the total size before the later pieces prove
  // their counts: refuse totals no memory could hold first.
  require_memory(double(total_points) * 24.0 * 2.0 + double(total_cells) * 32.0,
                 fmt::format("{}: {} points and {} cells", ctx.source, total_points, total_cells));

  UnstructuredGrid grid;
  grid.cell_offsets.push_back(0);
  for (const XMLElement* piece = grid_element->FirstChildElement("Piece"); piece;
       piece = piece->NextSiblingElement("Piece")) {
    const auto points = static_cast<std::size_t>(piece->Int64Attribute("NumberOfPoints"));
    const auto cells = static_cast<std::size_t>(piece->Int64Attribute("NumberOfCells"));
    const std::size_t first_point = grid.points.size();
    const std::size_t first_cell = grid.cell_types.size();
    const XMLElement* points_element = child(*piece, "Points", ctx.source);
    const XMLElement* coordinates = child(*points_element, "DataArray", ctx.source);
    ArrayInfo xyz = read_data_array(ctx, *coordinates, points, "Points");
    if (xyz.components != 3)
      throw InputError(fmt::format("{}: Points have {} components, expected 3", ctx.source, xyz.components));
    for (std::size_t k = 0; k < xyz.values.size(); ++k)
      if (!std::isfinite(xyz.values[k]))
        throw InputError(fmt::format("{}: Points DataArray \"{}\": value {} (point {}, {}) is {}, not a finite number",
                                     ctx.source, xyz.name, k, first_point + k / 3, "xyz"[k % 3], xyz.values[k]));
    for (std::size_t p = 0; p < points; ++p)
      grid.points.emplace_back(xyz.values[3 * p], xyz.values[3 * p + 1], xyz.values[3 * p + 2]);

    const XMLElement* cells_element = child(*piece, "Cells", ctx.source);
    const XMLElement *connectivity = nullptr, *offsets = nullptr, *types = nullptr;
    for (const XMLElement* e = cells_element->FirstChildElement("DataArray"); e;
         e = e->NextSiblingElement("DataArray")) {
      const std::string name = e->Attribute("Name") ? e->Attribute("Name") : "";
      if (name == "connectivity") connectivity = e;
      if (name == "offsets") offsets = e;
      if (name == "types") types = e;
    }
    if (!connectivity || !offsets || !types)
      throw InputError(fmt::format("{}: <Cells> needs DataArrays named connectivity, offsets and types", ctx.source));
    const ArrayInfo offset_values = read_data_array(ctx, *offsets, cells, "Cells");
    const ArrayInfo type_values = read_data_array(ctx, *types, cells, "Cells");
    const double connectivity_size = cells == 0 ? 0.0 : offset_values.values.back();
    if (!io_detail::is_whole_in(connectivity_size, 0.0, 64.0 * double(cells)))
      throw InputError(fmt::format("{}: cell offsets end at {}, not a valid connectivity size for {} cells", ctx.source,
                                   connectivity_size, cells));
    const ArrayInfo ids = read_data_array(ctx, *connectivity, static_cast<std::size_t>(connectivity_size), "Cells");
    const std::int64_t base = static_cast<std::int64_t>(grid.connectivity.size());
    std::int64_t previous = 0;
    for (std::size_t c = 0; c < cells; ++c) {
      if (!io_detail::is_whole_in(offset_values.values[c], 0.0, connectivity_size))
        throw InputError(fmt::format("{}: cell {}'s offset {} is not a whole number from 0 to {}", ctx.source,
                                     first_cell + c, offset_values.values[c], connectivity_size));
      const auto end = static_cast<std::int64_t>(offset_values.values[c]);
      if (end < previous)
        throw InputError(fmt::format("{}: cell offsets decrease at cell {}", ctx.source, first_cell + c));
      previous = end;
      grid.cell_offsets.push_back(base + end);
      if (!io_detail::is_whole_in(type_values.values[c], 0.0, 255.0))
        throw InputError(fmt::format("{}: cell {} has type {}, not a VTK cell type (a whole number from 0 to 255)",
                                     ctx.source, first_cell + c, type_values.values[c]));
      grid.cell_types.push_back(static_cast<std::uint8_t>(type_values.values[c]));
    }
    for (std::size_t k = 0; k < ids.values.size(); ++k) {
      const double id = ids.values[k];
      if (!io_detail::is_whole_in(id, 0.0, double(points) - 1.0))
        throw InputError(fmt::format("{}: connectivity entry {} is {}, not a point of the piece (0 to {})", ctx.source,
                                     k, id, points == 0 ? -1 : std::int64_t(points) - 1));
      grid.connectivity.push_back(static_cast<std::int64_t>(id) + static_cast<std::int64_t>(first_point));
    }
    read_data_section(ctx, piece->FirstChildElement("PointData"), points, grid.point_data, "PointData", first_point,
                      total_points);
    read_data_section(ctx, piece->FirstChildElement("CellData"), cells, grid.cell_data, "CellData", first_cell,
                      total_cells);
  }
  return grid;
}

namespace {

class VtuWriter {
 public:
  explicit VtuWriter(const VtuWriteOptions& options) : m_options(options) {}

  // Emits a DataArray element for `count` values of type T converted from doubles.
  template <class T>
  void array(std::string& xml, const char* type, const std::string& name, int components, std::size_t count,
             const std::function<double(std::size_t)>& value) {
    xml += fmt::format(R"(        <DataArray type="{}" Name="{}" NumberOfComponents="{}" format="{}")", type, name,
                       components, format_name());
    if (m_options.encoding == VtuEncoding::Ascii) {
      xml += ">\n          ";
      for (std::size_t k = 0; k < count; ++k) {
        if constexpr (std::is_floating_point_v<T>)
          xml += fmt::format("{:.17g} ", value(k));
        else
          xml += fmt::format("{} ", static_cast<std::int64_t>(value(k)));
        if (k % 12 == 11) xml += "\n          ";
      }
      xml += "\n        </DataArray>\n";
      return;
    }
    std::string raw(count * sizeof(T), '\0');
    for (std::size_t k = 0; k < count; ++k) {
      const T v = static_cast<T>(value(k));
      std::memcpy(raw.data() + k * sizeof(T), &v, sizeof(T));
    }
    const std::string block = pack(raw);
    if (m_options.encoding == VtuEncoding::Binary) {
      xml += ">\n          " + block + "\n        </DataArray>\n";
    } else {
      xml += fmt::format(" offset=\"{}\"/>\n", m_appended.size());
      m_appended += block;
    }
  }

  const std::string& appended() const { return m_appended; }

 private:
  const char* format_name() const {
    return m_options.encoding == VtuEncoding::Ascii    ? "ascii"
           : m_options.encoding == VtuEncoding::Binary ? "binary"
                                                       : "appended";
  }
  static std::string word(std::uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), 8); }

  // [header][data] as the file stores it: header and data base64-encoded separately, as VTK does.
  std::string pack(const std::string& raw) const {
    const bool base64 = m_options.encoding == VtuEncoding::Binary || m_options.base64_appended;
    std::string header, data;
    if (!m_options.compress) {
      header = word(raw.size());
      data = raw;
    } else {
      constexpr std::size_t kBlock = 32768;
      const std::size_t blocks = (raw.size() + kBlock - 1) / kBlock;
      std::vector<std::string> compressed;
      for (std::size_t b = 0; b < blocks; ++b)
        compressed.push_back(io_detail::deflate(std::string_view(raw).substr(b * kBlock, kBlock)));
      header = word(blocks) + word(kBlock) + word(blocks == 0 ? 0 : raw.size() - (blocks - 1) * kBlock);
      for (const auto& c : compressed) header += word(c.size()), data += c;
    }
    return base64 ? io_detail::base64_encode(header) + io_detail::base64_encode(data) : header + data;
  }

  VtuWriteOptions m_options;
  std::string m_appended;
};

}  // namespace

void write_vtu(const std::filesystem::path& path, const UnstructuredGrid& grid, const VtuWriteOptions& options) {
  if (options.encoding == VtuEncoding::Ascii && options.compress)
    throw InputError(fmt::format("{}: ascii VTU data cannot be compressed", path.string()));
  if (!io_detail::host_is_little_endian()) throw IoError("write_vtu: big-endian hosts are not supported");
  VtuWriter writer(options);
  std::string xml =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\"";
  if (options.compress) xml += " compressor=\"vtkZLibDataCompressor\"";
  xml += ">\n  <UnstructuredGrid>\n";
  xml += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", grid.points.size(), grid.num_cells());
  auto data_section = [&](const char* tag, const std::map<std::string, DataArray>& arrays) {
    if (arrays.empty()) return;
    xml += fmt::format("      <{}>\n", tag);
    for (const auto& [name, array] : arrays) {
      const DataArray& a = array;  // a structured binding cannot be captured before C++20's P1091 (clang 14)
      writer.array<double>(xml, "Float64", name, a.components, a.values.size(),
                           [&](std::size_t k) { return a.values[k]; });
    }
    xml += fmt::format("      </{}>\n", tag);
  };
  data_section("PointData", grid.point_data);
  data_section("CellData", grid.cell_data);
  xml += "      <Points>\n";
  writer.array<double>(xml, "Float64", "Points", 3, 3 * grid.points.size(),
                       [&](std::size_t k) { return grid.points[k / 3][static_cast<int>(k % 3)]; });
  xml += "      </Points>\n      <Cells>\n";
  writer.array<std::int64_t>(xml, "Int64", "connectivity", 1, grid.connectivity.size(),
                             [&](std::size_t k) { return static_cast<double>(grid.connectivity[k]); });
  writer.array<std::int64_t>(xml, "Int64", "offsets", 1, grid.num_cells(),
                             [&](std::size_t k) { return static_cast<double>(grid.cell_offsets[k + 1]); });
  writer.array<std::uint8_t>(xml, "UInt8", "types", 1, grid.num_cells(),
                             [&](std::size_t k) { return static_cast<double>(grid.cell_types[k]); });
  xml += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n";
  if (options.encoding == VtuEncoding::Appended) {
    xml += fmt::format("  <AppendedData encoding=\"{}\">\n   _", options.base64_appended ? "base64" : "raw");
    xml += writer.appended();
    xml += "\n  </AppendedData>\n";
  }
  xml += "</VTKFile>\n";
  write_file_atomically(path, xml);
}

}  // namespace warpslice
