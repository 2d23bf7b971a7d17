#include "warpslice/io/tetgen_files.hpp"

#include <cmath>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/number_token.hpp"
#include "warpslice/io/atomic_file.hpp"

namespace warpslice {
namespace {

// Lines of a TetGen file with comments ('#' to end of line) and blank lines removed.
std::vector<std::string> content_lines(const std::filesystem::path& path) {
  std::istringstream in(read_file(path));
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  }
  return lines;
}

std::vector<double> numbers(const std::string& line, std::size_t at_least, const std::string& where) {
  std::istringstream in(line);
  std::vector<double> v;
  for (std::string token; in >> token;) {
    const std::optional<double> x = number_token(token);
    if (!x)
      throw InputError(
          fmt::format("{}: \"{}\" in \"{}\" is not a number", where, printable(token, 20), printable(line, 60)));
    v.push_back(*x);
  }
  if (v.size() < at_least)
    throw InputError(fmt::format("{}: expected at least {} numbers in \"{}\"", where, at_least, printable(line, 60)));
  return v;
}

// A header count: a whole number in [lo, hi].
std::int64_t header_integer(double v, std::int64_t lo, std::int64_t hi, const char* what, const std::string& where) {
  if (!(v >= double(lo) && v <= double(hi)) || v != std::floor(v))
    throw InputError(
        fmt::format("{}: the header's {} is {}, expected a whole number from {} to {}", where, what, v, lo, hi));
  return static_cast<std::int64_t>(v);
}

}  // namespace

UnstructuredGrid read_tetgen_files(const std::filesystem::path& path) {
  std::filesystem::path stem = path;
  if (stem.extension() == ".node" || stem.extension() == ".ele") stem.replace_extension();
  const auto node_path = std::filesystem::path(stem).concat(".node");
  const auto ele_path = std::filesystem::path(stem).concat(".ele");

  const auto node_lines = content_lines(node_path);
  const std::string node_source = node_path.string();
  if (node_lines.empty()) throw InputError(fmt::format("{}: empty file", node_source));
  const auto node_header = numbers(node_lines[0], 1, node_source);
  const auto count = header_integer(node_header[0], 0, std::int64_t{1} << 31, "point count", node_source);
  const auto dim = node_header.size() > 1 ? header_integer(node_header[1], 0, 1000, "dimension", node_source) : 3;
  const auto point_attributes =
      node_header.size() > 2 ? header_integer(node_header[2], 0, 1000, "attribute count", node_source) : 0;
  const auto markers =
      node_header.size() > 3 ? header_integer(node_header[3], 0, 1, "boundary marker flag", node_source) : 0;
  if (dim != 3) throw InputError(fmt::format("{}: dimension {} (expected 3)", node_source, dim));
  if (count < 0 || static_cast<std::size_t>(count) + 1 > node_lines.size())
    throw InputError(
        fmt::format("{}: header announces {} points but the file lists {}", node_source, count, node_lines.size() - 1));
  UnstructuredGrid grid;
  std::int64_t first_index = 0;
  for (std::int64_t p = 0; p < count; ++p) {
    const auto v = numbers(node_lines[p + 1], static_cast<std::size_t>(4 + point_attributes + markers), node_source);
    if (p == 0) first_index = header_integer(v[0], 0, 1, "first point number", node_source);
    if (v[0] != double(first_index + p))
      throw InputError(fmt::format("{}: point {} is numbered {}, expected {}", node_source, p, v[0], first_index + p));
    grid.points.emplace_back(v[1], v[2], v[3]);
  }

  const auto ele_lines = content_lines(ele_path);
  const std::string ele_source = ele_path.string();
  if (ele_lines.empty()) throw InputError(fmt::format("{}: empty file", ele_source));
  const auto ele_header = numbers(ele_lines[0], 2, ele_source);
  const auto tets = header_integer(ele_header[0], 0, std::int64_t{1} << 31, "tetrahedron count", ele_source);
  const auto per_tet = header_integer(ele_header[1], 4, 10, "nodes per tetrahedron", ele_source);
  const auto attributes =
      ele_header.size() > 2 ? header_integer(ele_header[2], 0, 1000, "attribute count", ele_source) : 0;
  if (per_tet != 4 && per_tet != 10)
    throw InputError(fmt::format("{}: {} nodes per tetrahedron (expected 4 or 10)", ele_source, per_tet));
  if (tets < 0 || static_cast<std::size_t>(tets) + 1 > ele_lines.size())
    throw InputError(fmt::format("{}: header announces {} tetrahedra but the file lists {}", ele_source, tets,
                                 ele_lines.size() - 1));
  // TetGen's -o2 mid-edge order: (2,3),(0,3),(0,1),(1,2),(1,3),(0,2); VTK's: (0,1),(1,2),(0,2),(0,3),(1,3),(2,3).
  static constexpr int kTetgenToVtk[10] = {0, 1, 2, 3, 6, 7, 9, 5, 8, 4};
  grid.cell_offsets.push_back(0);
  DataArray labels;
  for (std::int64_t e = 0; e < tets; ++e) {
    const auto v = numbers(ele_lines[e + 1], static_cast<std::size_t>(1 + per_tet + attributes), ele_source);
    for (int k = 0; k < per_tet; ++k) {
      const double id = v[1 + (per_tet == 10 ? kTetgenToVtk[k] : k)] - static_cast<double>(first_index);
      if (!(id >= 0 && id < static_cast<double>(count)) || id != std::floor(id))
        throw InputError(fmt::format("{}: tetrahedron {} refers to point {}, which {} does not have", ele_source, e,
                                     v[1 + k], node_source));
      grid.connectivity.push_back(static_cast<std::int64_t>(id));
    }
    grid.cell_offsets.push_back(static_cast<std::int64_t>(grid.connectivity.size()));
    grid.cell_types.push_back(per_tet == 4 ? 10 : 24);
    if (attributes > 0) labels.values.push_back(v[1 + per_tet]);
  }
  if (attributes > 0) grid.cell_data["material_id"] = std::move(labels);
  return grid;
}

}  // namespace warpslice
