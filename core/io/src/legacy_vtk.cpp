#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <optional>

#include <fmt/format.h>

#include "binary.hpp"
#include "text_cursor.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/number_token.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/vtk_unstructured_grid.hpp"

namespace warpslice {
namespace {

// Reads a legacy VTK file token by token; in BINARY files, arrays are raw big-endian bytes that
// start right after the newline ending their header line.
class LegacyReader : public io_detail::TextCursor {
 public:
  using TextCursor::TextCursor;

  std::int64_t integer(std::int64_t lo, std::int64_t hi, const char* what) {
    const std::string t = token();
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || v < lo || v > hi)
      fail(fmt::format("{} must be an integer in [{}, {}], got \"{}\"", what, lo, hi, printable(t, 20)));
    return v;
  }

  // `count` values of the named VTK type, ASCII or big-endian binary.
  std::vector<double> values(std::size_t count, const std::string& type, bool binary, const std::string& what) {
    std::vector<double> out;
    if (!binary) {
      // Each ASCII value takes at least one character and one separator: a count the rest of the
      // file cannot hold is refused before anything is allocated for it.
      if (double(count) > 0.5 * double(m_text.size() - std::min(m_at, m_text.size())) + 1.0)
        fail(fmt::format("{}: expected {} values, but the rest of the file holds at most {}", what, count,
                         (m_text.size() - std::min(m_at, m_text.size()) + 1) / 2));
      out.reserve(count);
      for (std::size_t k = 0; k < count; ++k) {
        const std::string t = token();
        const std::optional<double> v = number_token(t);
        if (!v) fail(fmt::format("{}: value {} is \"{}\", not a number", what, k, printable(t, 20)));
        out.push_back(*v);
      }
      return out;
    }
    const int width = type_width(type, what);
    // The binary block starts after the end of the header line.
    while (m_at < m_text.size() && m_text[m_at] != '\n') ++m_at;
    ++m_at;
    if (m_at > m_text.size() || (m_text.size() - m_at) / width < count)
      fail(fmt::format("{}: expected {} binary values of type {}, but the file ends first", what, count, type));
    out.reserve(count);
    std::string raw = m_text.substr(m_at, count * width);
    m_at += count * width;
    if (io_detail::host_is_little_endian()) io_detail::swap_bytes(raw.data(), raw.size(), width);
    for (std::size_t k = 0; k < count; ++k) out.push_back(decode(type, raw.data() + k * width));
    return out;
  }

 private:
  enum class Kind { Signed, Unsigned, Float };
  struct TypeInfo {
    int width;
    Kind kind;
  };

  // Legacy type names, with VTK 9's fixed-width spellings (vtktypeint32, ...).
  TypeInfo type_info(const std::string& type, const std::string& what) const {
    static const std::pair<const char*, TypeInfo> types[] = {{"char", {1, Kind::Signed}},
                                                             {"unsigned_char", {1, Kind::Unsigned}},
                                                             {"short", {2, Kind::Signed}},
                                                             {"unsigned_short", {2, Kind::Unsigned}},
                                                             {"int", {4, Kind::Signed}},
                                                             {"unsigned_int", {4, Kind::Unsigned}},
                                                             {"long", {8, Kind::Signed}},
                                                             {"unsigned_long", {8, Kind::Unsigned}},
                                                             {"vtkIdType", {4, Kind::Signed}},
                                                             {"float", {4, Kind::Float}},
                                                             {"double", {8, Kind::Float}},
                                                             {"vtktypeint8", {1, Kind::Signed}},
                                                             {"vtktypeuint8", {1, Kind::Unsigned}},
                                                             {"vtktypeint16", {2, Kind::Signed}},
                                                             {"vtktypeuint16", {2, Kind::Unsigned}},
                                                             {"vtktypeint32", {4, Kind::Signed}},
                                                             {"vtktypeuint32", {4, Kind::Unsigned}},
                                                             {"vtktypeint64", {8, Kind::Signed}},
                                                             {"vtktypeuint64", {8, Kind::Unsigned}},
                                                             {"vtktypefloat32", {4, Kind::Float}},
                                                             {"vtktypefloat64", {8, Kind::Float}}};
    for (const auto& [name, info] : types)
      if (type == name) return info;
    fail(fmt::format("{}: unknown data type \"{}\"", what, printable(type, 30)));
  }

  int type_width(const std::string& type, const std::string& what) const { return type_info(type, what).width; }

  double decode(const std::string& type, const char* p) const {
    const TypeInfo info = type_info(type, type);
    auto get = [p]<class T>(T) {
      T v;
      std::memcpy(&v, p, sizeof(T));
      return static_cast<double>(v);
    };
    switch (info.kind) {
      case Kind::Float: return info.width == 4 ? get(float{}) : get(double{});
      case Kind::Signed:
        return info.width == 1   ? get(std::int8_t{})
               : info.width == 2 ? get(std::int16_t{})
               : info.width == 4 ? get(std::int32_t{})
                                 : get(std::int64_t{});
      case Kind::Unsigned:
        return info.width == 1   ? get(std::uint8_t{})
               : info.width == 2 ? get(std::uint16_t{})
               : info.width == 4 ? get(std::uint32_t{})
                                 : get(std::uint64_t{});
    }
    return 0.0;
  }
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

constexpr std::int64_t kMaxCount = std::int64_t{1} << 31;

// A node id read as a number: whole and non-negative (the mesh checks it against the points).
std::int64_t node_id(const LegacyReader& in, double id, const char* what) {
  if (!io_detail::is_whole_in(id, 0.0, double(kMaxCount)))
    in.fail(fmt::format("{}: node id {} is not a whole number from 0 to {}", what, id, kMaxCount));
  return static_cast<std::int64_t>(id);
}

// One SCALARS, VECTORS, NORMALS or FIELD block; `kind` has been read already.
void read_attributes(LegacyReader& in, const std::string& kind, bool binary, std::size_t tuples,
                     std::map<std::string, DataArray>& out, const char* owner) {
  const std::string name = in.token();
  if (kind == "SCALARS") {
    const std::string type = in.token();
    // An optional component count precedes the LOOKUP_TABLE line.
    std::string next = in.token();
    int components = 1;
    if (next != "LOOKUP_TABLE") {
      components = next.size() == 1 && next[0] >= '1' && next[0] <= '4' ? next[0] - '0' : 0;
      if (components == 0)
        in.fail(fmt::format("{} SCALARS {}: bad component count \"{}\" (1 to 4)", owner, printable(name, 30),
                            printable(next, 20)));
      next = in.token();
    }
    if (next != "LOOKUP_TABLE") in.fail(fmt::format("{} SCALARS {}: expected LOOKUP_TABLE", owner, name));
    in.token();  // table name
    out[name] = {components, in.values(tuples * components, type, binary, fmt::format("{} SCALARS {}", owner, name))};
  } else if (kind == "VECTORS" || kind == "NORMALS") {
    const std::string type = in.token();
    out[name] = {3, in.values(tuples * 3, type, binary, fmt::format("{} {} {}", owner, kind, name))};
  } else if (kind == "FIELD") {
    const auto arrays = in.integer(0, 1000, "FIELD array count");
    for (std::int64_t a = 0; a < arrays; ++a) {
      const std::string array_name = in.token();
      const auto components = static_cast<int>(in.integer(1, 64, "FIELD component count"));
      const auto count = static_cast<std::size_t>(in.integer(0, kMaxCount, "FIELD tuple count"));
      const std::string type = in.token();
      if (count != tuples)
        in.fail(fmt::format("{} FIELD array {} has {} tuples, expected {}", owner, array_name, count, tuples));
      out[array_name] = {components,
                         in.values(count * components, type, binary, fmt::format("{} FIELD {}", owner, array_name))};
    }
  } else {
    in.fail(fmt::format("{}: attribute {} is not supported (use SCALARS, VECTORS or FIELD)", owner, kind));
  }
}

}  // namespace

UnstructuredGrid read_legacy_vtk(const std::filesystem::path& path) {
  LegacyReader in(read_file(path), path.string());
  const std::string version = in.line();
  if (version.rfind("# vtk DataFile Version", 0) != 0) in.fail("first line is not \"# vtk DataFile Version x.x\"");
  const bool version5 = version.find("5.") != std::string::npos;
  in.line();  // title
  const std::string encoding = lower(in.token());
  if (encoding != "ascii" && encoding != "binary")
    in.fail(fmt::format("expected ASCII or BINARY, got \"{}\"", encoding));
  const bool binary = encoding == "binary";
  if (in.token() != "DATASET" || in.token() != "UNSTRUCTURED_GRID") in.fail("expected DATASET UNSTRUCTURED_GRID");

  UnstructuredGrid grid;
  std::size_t cells = 0;
  bool have_cells = false, have_types = false;
  std::map<std::string, DataArray>* attributes = nullptr;
  std::size_t attribute_tuples = 0;
  const char* owner = "";
  while (!in.at_end()) {
    const std::string keyword = in.token();
    if (keyword == "POINTS") {
      const auto n = static_cast<std::size_t>(in.integer(0, kMaxCount, "POINTS count"));
      const auto xyz = in.values(3 * n, in.token(), binary, "POINTS");
      for (std::size_t p = 0; p < n; ++p) grid.points.emplace_back(xyz[3 * p], xyz[3 * p + 1], xyz[3 * p + 2]);
    } else if (keyword == "CELLS" && version5) {
      const auto offsets_count = in.integer(1, kMaxCount, "CELLS offsets count");
      const auto connectivity_count = in.integer(0, kMaxCount, "CELLS connectivity count");
      if (in.token() != "OFFSETS") in.fail("expected OFFSETS after CELLS");
      const auto offsets = in.values(static_cast<std::size_t>(offsets_count), in.token(), binary, "OFFSETS");
      if (in.token() != "CONNECTIVITY") in.fail("expected CONNECTIVITY after OFFSETS");
      const auto ids = in.values(static_cast<std::size_t>(connectivity_count), in.token(), binary, "CONNECTIVITY");
      cells = static_cast<std::size_t>(offsets_count - 1);
      for (std::size_t k = 0; k < offsets.size(); ++k) {
        if (!io_detail::is_whole_in(offsets[k], 0.0, double(connectivity_count)) ||
            (k > 0 && offsets[k] < offsets[k - 1]))
          in.fail(fmt::format("OFFSETS entry {} is {}, not a whole number from the previous offset to {}", k,
                              offsets[k], connectivity_count));
        grid.cell_offsets.push_back(static_cast<std::int64_t>(offsets[k]));
      }
      for (double id : ids) grid.connectivity.push_back(node_id(in, id, "CONNECTIVITY"));
      if (grid.cell_offsets.front() != 0 || grid.cell_offsets.back() != connectivity_count)
        in.fail("OFFSETS must start at 0 and end at the connectivity count");
      have_cells = true;
    } else if (keyword == "CELLS") {
      cells = static_cast<std::size_t>(in.integer(0, kMaxCount, "CELLS count"));
      const auto size = static_cast<std::size_t>(in.integer(0, kMaxCount, "CELLS size"));
      const auto list = in.values(size, "int", binary, "CELLS");
      grid.cell_offsets.push_back(0);
      std::size_t at = 0;
      for (std::size_t c = 0; c < cells; ++c) {
        if (at >= list.size()) in.fail(fmt::format("CELLS list ends at cell {} of {}", c, cells));
        if (!io_detail::is_whole_in(list[at], 1.0, 64.0))
          in.fail(fmt::format("CELLS: cell {} has a bad node count {}", c, list[at]));
        const auto k = static_cast<std::size_t>(list[at]);
        if (at + 1 + k > list.size()) in.fail(fmt::format("CELLS: cell {} runs past the end of the list", c));
        for (std::size_t j = 0; j < k; ++j) grid.connectivity.push_back(node_id(in, list[at + 1 + j], "CELLS"));
        grid.cell_offsets.push_back(static_cast<std::int64_t>(grid.connectivity.size()));
        at += 1 + k;
      }
      have_cells = true;
    } else if (keyword == "CELL_TYPES") {
      const auto n = static_cast<std::size_t>(in.integer(0, kMaxCount, "CELL_TYPES count"));
      for (double t : in.values(n, "int", binary, "CELL_TYPES")) {
        if (!io_detail::is_whole_in(t, 0.0, 255.0))
          in.fail(fmt::format("CELL_TYPES: cell {} has type {}, not a VTK cell type (a whole number from 0 to 255)",
                              grid.cell_types.size(), t));
        grid.cell_types.push_back(static_cast<std::uint8_t>(t));
      }
      have_types = true;
    } else if (keyword == "POINT_DATA" || keyword == "CELL_DATA") {
      attribute_tuples = static_cast<std::size_t>(in.integer(0, kMaxCount, "data count"));
      const bool point = keyword == "POINT_DATA";
      if (attribute_tuples != (point ? grid.points.size() : cells))
        in.fail(fmt::format("{} {} does not match the {} {}", keyword, attribute_tuples,
                            point ? grid.points.size() : cells, point ? "points" : "cells"));
      attributes = point ? &grid.point_data : &grid.cell_data;
      owner = point ? "POINT_DATA" : "CELL_DATA";
    } else if (keyword == "SCALARS" || keyword == "VECTORS" || keyword == "NORMALS" || keyword == "FIELD") {
      if (!attributes) in.fail(fmt::format("{} before POINT_DATA or CELL_DATA", keyword));
      read_attributes(in, keyword, binary, attribute_tuples, *attributes, owner);
    } else if (keyword == "METADATA") {
      // Skip the block up to its terminating blank line.
      while (!in.at_end() && !in.line().empty()) {
      }
    } else {
      in.fail(fmt::format("unexpected keyword \"{}\"", printable(keyword, 30)));
    }
  }
  if (!have_cells || !have_types) in.fail("CELLS or CELL_TYPES is missing");
  if (grid.cell_types.size() != cells)
    in.fail(fmt::format("CELL_TYPES lists {} cells but CELLS has {}", grid.cell_types.size(), cells));
  return grid;
}

void write_legacy_vtk(const std::filesystem::path& path, const UnstructuredGrid& grid) {
  std::string out = "# vtk DataFile Version 4.2\nwarpslice mesh\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  out += fmt::format("POINTS {} double\n", grid.points.size());
  for (const Vec3& p : grid.points) out += fmt::format("{:.17g} {:.17g} {:.17g}\n", p.x(), p.y(), p.z());
  out += fmt::format("CELLS {} {}\n", grid.num_cells(), grid.num_cells() + grid.connectivity.size());
  for (std::size_t c = 0; c < grid.num_cells(); ++c) {
    out += fmt::format("{}", grid.cell_offsets[c + 1] - grid.cell_offsets[c]);
    for (std::int64_t k = grid.cell_offsets[c]; k < grid.cell_offsets[c + 1]; ++k)
      out += fmt::format(" {}", grid.connectivity[k]);
    out += '\n';
  }
  out += fmt::format("CELL_TYPES {}\n", grid.num_cells());
  for (std::uint8_t t : grid.cell_types) out += fmt::format("{}\n", t);
  auto field = [&](const char* section, std::size_t tuples, const std::map<std::string, DataArray>& arrays) {
    if (arrays.empty()) return;
    out += fmt::format("{} {}\nFIELD FieldData {}\n", section, tuples, arrays.size());
    for (const auto& [name, a] : arrays) {
      out += fmt::format("{} {} {} double\n", name, a.components, a.num_tuples());
      for (std::size_t k = 0; k < a.values.size(); ++k)
        out += fmt::format("{:.17g}{}", a.values[k], (k + 1) % a.components == 0 ? "\n" : " ");
    }
  };
  field("POINT_DATA", grid.points.size(), grid.point_data);
  field("CELL_DATA", grid.num_cells(), grid.cell_data);
  write_file_atomically(path, out);
}

}  // namespace warpslice
