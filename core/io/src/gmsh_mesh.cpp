#include "warpslice/io/gmsh_mesh.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <unordered_map>

#include <fmt/format.h>

#include "binary.hpp"
#include "text_cursor.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/number_token.hpp"
#include "warpslice/io/atomic_file.hpp"

namespace warpslice {
namespace {

// A Gmsh volume element as VTK has it: VTK node k is Gmsh node gmsh_node[k].
struct VolumeType {
  int gmsh;
  int vtk;
  int nodes;
  std::array<int, 10> gmsh_node;
  const char* name;
};

constexpr VolumeType kVolumeTypes[] = {
    {4, 10, 4, {0, 1, 2, 3}, "4-node tetrahedron"},
    {11, 24, 10, {0, 1, 2, 3, 4, 5, 6, 7, 9, 8}, "10-node tetrahedron"},
    {5, 12, 8, {0, 1, 2, 3, 4, 5, 6, 7}, "8-node hexahedron"},
    {6, 13, 6, {0, 2, 1, 3, 5, 4}, "6-node prism"},
    {7, 14, 5, {0, 1, 2, 3, 4}, "5-node pyramid"},
};

const VolumeType* volume_type(int gmsh) {
  for (const VolumeType& t : kVolumeTypes)
    if (t.gmsh == gmsh) return &t;
  return nullptr;
}

const VolumeType* volume_type_of_vtk(int vtk) {
  for (const VolumeType& t : kVolumeTypes)
    if (t.vtk == vtk) return &t;
  return nullptr;
}

// Nodes per element of the types a file may hold besides volumes (Gmsh's numbering): a binary
// block of them is skipped by its size. Volume types other than ours are named in the error.
int other_type_nodes(int gmsh) {
  switch (gmsh) {
    case 15: return 1;   // point
    case 1: return 2;    // 2-node line
    case 8: return 3;    // 3-node line
    case 26: return 4;   // 4-node line
    case 2: return 3;    // 3-node triangle
    case 9: return 6;    // 6-node triangle
    case 20: return 9;   // 9-node triangle
    case 21: return 10;  // 10-node triangle
    case 3: return 4;    // 4-node quadrangle
    case 16: return 8;   // 8-node quadrangle
    case 10: return 9;   // 9-node quadrangle
    case 17: return 20;  // 20-node hexahedron
    case 12: return 27;  // 27-node hexahedron
    case 18: return 15;  // 15-node prism
    case 13: return 18;  // 18-node prism
    case 19: return 13;  // 13-node pyramid
    case 14: return 14;  // 14-node pyramid
    case 29: return 20;  // 20-node tetrahedron
    default: return -1;
  }
}

bool is_volume_type(int gmsh) {
  return volume_type(gmsh) != nullptr || gmsh == 17 || gmsh == 12 || gmsh == 18 || gmsh == 13 || gmsh == 19 ||
         gmsh == 14 || gmsh == 29;
}

class MshReader : public io_detail::TextCursor {
 public:
  using TextCursor::TextCursor;

  // The next "$Name" line, or nothing at the end of the file.
  std::optional<std::string> section() {
    while (!at_end()) {
      const std::string l = line();
      if (!l.empty() && l[0] == '$') return l.substr(1);
    }
    return std::nullopt;
  }
  void expect_end(const std::string& name) {
    if (at_end()) fail(fmt::format("${} does not end with $End{} (the file ends first)", name, name));
    const std::string l = line();
    if (l != "$End" + name)
      fail(fmt::format("${} does not end with $End{} (found \"{}\")", name, name, printable(l, 40)));
  }
  void skip_section(const std::string& name) {
    const std::string end = "\n$End" + name;
    const auto at = m_text.find(end, m_at == 0 ? 0 : m_at - 1);
    if (at == std::string::npos) fail(fmt::format("${} has no $End{}", printable(name, 40), printable(name, 40)));
    m_at = at + 1;
    line();
  }

  void set_binary(bool binary, bool swap) { m_binary = binary, m_swap = swap; }
  bool binary() const { return m_binary; }

  // A count, tag or size: ASCII integer, or binary size_t (8 bytes).
  std::uint64_t size_value(const char* what, std::uint64_t max) {
    std::uint64_t v = 0;
    if (m_binary) {
      v = raw<std::uint64_t>(what);
    } else {
      const std::string t = token();
      char* end = nullptr;
      const long long parsed = std::strtoll(t.c_str(), &end, 10);
      if (end == t.c_str() || *end != '\0' || parsed < 0)
        fail(fmt::format("{} must be a whole number, got \"{}\"", what, printable(t, 20)));
      v = static_cast<std::uint64_t>(parsed);
    }
    if (v > max) fail(fmt::format("{} is {}, above the {} this file can hold", what, v, max));
    return v;
  }
  // An int (a dimension, entity tag, element type, flag): ASCII integer, or binary int (4 bytes).
  std::int64_t int_value(const char* what, std::int64_t lo, std::int64_t hi) {
    std::int64_t v = 0;
    if (m_binary) {
      v = raw<std::int32_t>(what);
    } else {
      const std::string t = token();
      char* end = nullptr;
      v = std::strtoll(t.c_str(), &end, 10);
      if (end == t.c_str() || *end != '\0')
        fail(fmt::format("{} must be an integer, got \"{}\"", what, printable(t, 20)));
    }
    if (v < lo || v > hi) fail(fmt::format("{} must be in [{}, {}], got {}", what, lo, hi, v));
    return v;
  }
  double real_value(const char* what) {
    if (m_binary) return raw<double>(what);
    const std::string t = token();
    const std::optional<double> v = number_token(t);
    if (!v) fail(fmt::format("{}: \"{}\" is not a number", what, printable(t, 20)));
    return *v;
  }
  // Refuses a count of items of at least `bytes_each` bytes (ASCII: characters) each that the
  // rest of the file cannot hold, before anything is allocated for them.
  void check_fits(std::uint64_t count, double bytes_each, const char* what) const {
    if (double(count) * bytes_each > double(remaining()) + 1.0)
      fail(fmt::format("{} announces {} entries, more than the rest of the file holds", what, count));
  }

 private:
  template <class T>
  T raw(const char* what) {
    if (remaining() < sizeof(T)) fail(fmt::format("{}: the file ends inside binary data", what));
    char bytes[sizeof(T)];
    std::memcpy(bytes, m_text.data() + m_at, sizeof(T));
    if (m_swap) io_detail::swap_bytes(bytes, sizeof(T), sizeof(T));
    m_at += sizeof(T);
    T v;
    std::memcpy(&v, bytes, sizeof(T));
    return v;
  }

  bool m_binary = false;
  bool m_swap = false;
};

constexpr std::uint64_t kMaxCount = 2'000'000'000;  // node and element ids are 32-bit

struct Reading {
  UnstructuredGrid grid;
  std::unordered_map<std::uint64_t, std::int64_t> point_of_tag;
  std::map<int, int> physical_of_volume;  // volume entity tag -> its first physical tag
  std::vector<int> cell_entity;           // volume entity of each cell
  std::vector<std::uint64_t> cell_tag;    // element tag of each cell: the cells' order
  bool have_entities = false;
};

void read_entities(MshReader& in, Reading& r) {
  std::array<std::uint64_t, 4> counts{};
  for (auto& c : counts) c = in.size_value("$Entities count", kMaxCount);
  for (int dim = 0; dim < 4; ++dim) {
    in.check_fits(counts[static_cast<std::size_t>(dim)], dim == 0 ? 8.0 : 16.0, "$Entities");
    for (std::uint64_t k = 0; k < counts[static_cast<std::size_t>(dim)]; ++k) {
      const auto tag = static_cast<int>(
          in.int_value("entity tag", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
      for (int c = 0; c < (dim == 0 ? 3 : 6); ++c) in.real_value("entity bounding box");
      const std::uint64_t physicals = in.size_value("number of physical tags", 1'000'000);
      in.check_fits(physicals, 1.0, "physical tags");
      for (std::uint64_t p = 0; p < physicals; ++p) {
        const auto physical = static_cast<int>(
            in.int_value("physical tag", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
        if (dim == 3 && p == 0) r.physical_of_volume[tag] = physical;
      }
      if (dim == 0) continue;
      const std::uint64_t bounding = in.size_value("number of bounding entities", kMaxCount);
      in.check_fits(bounding, 1.0, "bounding entities");
      for (std::uint64_t b = 0; b < bounding; ++b)
        in.int_value("bounding entity", std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    }
  }
  r.have_entities = true;
}

void add_point(MshReader& in, Reading& r, std::uint64_t tag, const Vec3& x) {
  if (tag == 0) in.fail("node tag 0: Gmsh's tags start at 1");
  if (!r.point_of_tag.emplace(tag, static_cast<std::int64_t>(r.grid.points.size())).second)
    in.fail(fmt::format("node {} is listed twice", tag));
  r.grid.points.push_back(x);
}

void read_nodes_41(MshReader& in, Reading& r) {
  const std::uint64_t blocks = in.size_value("$Nodes: number of entity blocks", kMaxCount);
  const std::uint64_t nodes = in.size_value("$Nodes: number of nodes", kMaxCount);
  in.size_value("$Nodes: smallest node tag", std::numeric_limits<std::uint64_t>::max());
  in.size_value("$Nodes: largest node tag", std::numeric_limits<std::uint64_t>::max());
  in.check_fits(nodes, in.binary() ? 32.0 : 8.0, "$Nodes");
  r.grid.points.reserve(nodes);
  r.point_of_tag.reserve(nodes);
  std::uint64_t seen = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    in.int_value("$Nodes: entity dimension", 0, 3);
    in.int_value("$Nodes: entity tag", std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    const bool parametric = in.int_value("$Nodes: parametric flag", 0, 1) == 1;
    const std::uint64_t count = in.size_value("$Nodes: nodes in block", kMaxCount);
    if (count > nodes - seen) in.fail(fmt::format("$Nodes: the blocks hold more than the {} nodes announced", nodes));
    if (parametric) in.fail("$Nodes: parametric coordinates (Mesh.SaveParametric) are not read; save without them");
    std::vector<std::uint64_t> tags(count);
    for (auto& t : tags) t = in.size_value("node tag", std::numeric_limits<std::uint64_t>::max());
    for (std::uint64_t k = 0; k < count; ++k) {
      Vec3 x;
      for (int d = 0; d < 3; ++d) x[d] = in.real_value("node coordinate");
      add_point(in, r, tags[k], x);
    }
    seen += count;
  }
  if (seen != nodes) in.fail(fmt::format("$Nodes announces {} nodes but its blocks hold {}", nodes, seen));
}

std::int64_t point_of(MshReader& in, const Reading& r, std::uint64_t tag, std::uint64_t element) {
  const auto it = r.point_of_tag.find(tag);
  if (it == r.point_of_tag.end())
    in.fail(fmt::format("element {} refers to node {}, which $Nodes does not list", element, tag));
  return it->second;
}

void add_cell(Reading& r, const VolumeType& type, const std::array<std::int64_t, 10>& gmsh_points, int entity,
              std::uint64_t tag) {
  r.cell_tag.push_back(tag);
  for (int k = 0; k < type.nodes; ++k)
    r.grid.connectivity.push_back(gmsh_points[static_cast<std::size_t>(type.gmsh_node[static_cast<std::size_t>(k)])]);
  r.grid.cell_offsets.push_back(static_cast<std::int64_t>(r.grid.connectivity.size()));
  r.grid.cell_types.push_back(static_cast<std::uint8_t>(type.vtk));
  r.cell_entity.push_back(entity);
}

[[noreturn]] void unsupported_volume(MshReader& in, int gmsh) {
  const int nodes = other_type_nodes(gmsh);
  in.fail(
      fmt::format("element type {} ({}volume element) is not supported; warpslice reads 4- and 10-node "
                  "tetrahedra, 8-node hexahedra, 6-node prisms and 5-node pyramids",
                  gmsh, nodes > 0 ? fmt::format("{}-node ", nodes) : std::string()));
}

void read_elements_41(MshReader& in, Reading& r) {
  const std::uint64_t blocks = in.size_value("$Elements: number of entity blocks", kMaxCount);
  const std::uint64_t elements = in.size_value("$Elements: number of elements", kMaxCount);
  in.size_value("$Elements: smallest element tag", std::numeric_limits<std::uint64_t>::max());
  in.size_value("$Elements: largest element tag", std::numeric_limits<std::uint64_t>::max());
  in.check_fits(elements, in.binary() ? 16.0 : 4.0, "$Elements");
  std::uint64_t seen = 0;
  for (std::uint64_t b = 0; b < blocks; ++b) {
    const auto dim = static_cast<int>(in.int_value("$Elements: entity dimension", 0, 3));
    const auto entity = static_cast<int>(
        in.int_value("$Elements: entity tag", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
    const auto gmsh = static_cast<int>(in.int_value("$Elements: element type", 1, 1000));
    const std::uint64_t count = in.size_value("$Elements: elements in block", kMaxCount);
    if (count > elements - seen)
      in.fail(fmt::format("$Elements: the blocks hold more than the {} elements announced", elements));
    seen += count;
    const VolumeType* type = volume_type(gmsh);
    if (dim == 3 && !type) unsupported_volume(in, gmsh);
    if (!type) {  // a point, line or surface element: skipped
      const int nodes = other_type_nodes(gmsh);
      if (in.binary()) {
        if (nodes < 0) in.fail(fmt::format("element type {} is unknown: its binary block cannot be skipped", gmsh));
        in.check_fits(count, 8.0 * (nodes + 1), "$Elements block");
        for (std::uint64_t k = 0; k < count * static_cast<std::uint64_t>(nodes + 1); ++k)
          in.size_value("element entry", std::numeric_limits<std::uint64_t>::max());
      } else {
        if (count > 0) in.line();  // the rest of the block's header line
        for (std::uint64_t k = 0; k < count; ++k) in.line();
      }
      continue;
    }
    in.check_fits(count, (in.binary() ? 8.0 : 2.0) * (type->nodes + 1), "$Elements block");
    r.grid.cell_types.reserve(r.grid.cell_types.size() + count);
    for (std::uint64_t k = 0; k < count; ++k) {
      const std::uint64_t tag = in.size_value("element tag", std::numeric_limits<std::uint64_t>::max());
      std::array<std::int64_t, 10> points{};
      for (int n = 0; n < type->nodes; ++n)
        points[static_cast<std::size_t>(n)] =
            point_of(in, r, in.size_value("element node", std::numeric_limits<std::uint64_t>::max()), tag);
      add_cell(r, *type, points, entity, tag);
    }
  }
  if (seen != elements) in.fail(fmt::format("$Elements announces {} elements but its blocks hold {}", elements, seen));
}

// MSH 2.2: "$Nodes n / tag x y z" and "$Elements n / tag type ntags tags... nodes...", ASCII only.
void read_nodes_22(MshReader& in, Reading& r) {
  const std::uint64_t nodes = in.size_value("$Nodes: number of nodes", kMaxCount);
  in.check_fits(nodes, 8.0, "$Nodes");
  r.grid.points.reserve(nodes);
  for (std::uint64_t k = 0; k < nodes; ++k) {
    const std::uint64_t tag = in.size_value("node tag", std::numeric_limits<std::uint64_t>::max());
    Vec3 x;
    for (int d = 0; d < 3; ++d) x[d] = in.real_value("node coordinate");
    add_point(in, r, tag, x);
  }
}

void read_elements_22(MshReader& in, Reading& r) {
  const std::uint64_t elements = in.size_value("$Elements: number of elements", kMaxCount);
  in.check_fits(elements, 8.0, "$Elements");
  bool any_tags = false;
  for (std::uint64_t k = 0; k < elements; ++k) {
    const std::uint64_t tag = in.size_value("element tag", std::numeric_limits<std::uint64_t>::max());
    const auto gmsh = static_cast<int>(in.int_value("element type", 1, 1000));
    const VolumeType* type = volume_type(gmsh);
    if (!type) {
      // MSH 2.2 does not say an element's dimension: only the lower-dimensional types known to be
      // such are skipped, so that no volume element of an unlisted type is dropped silently.
      if (is_volume_type(gmsh)) unsupported_volume(in, gmsh);
      if (other_type_nodes(gmsh) < 0)
        in.fail(fmt::format("element {} has element type {}, which warpslice does not know", tag, gmsh));
      in.line();
      continue;
    }
    const std::int64_t tags = in.int_value("number of element tags", 0, 1000);
    any_tags = any_tags || tags > 0;
    int physical = 0;
    for (std::int64_t t = 0; t < tags; ++t) {
      const auto v = static_cast<int>(
          in.int_value("element tag value", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
      if (t == 0) physical = v;
    }
    std::array<std::int64_t, 10> points{};
    for (int n = 0; n < type->nodes; ++n)
      points[static_cast<std::size_t>(n)] =
          point_of(in, r, in.size_value("element node", std::numeric_limits<std::uint64_t>::max()), tag);
    add_cell(r, *type, points, physical, tag);
    r.physical_of_volume[physical] = physical;  // 2.2 stores the physical tag per element
  }
  r.have_entities = any_tags;
}

// An ASCII $NodeData section: its first string tag names the array; the third integer tag
// counts the nodes, each line "tag value...". A later step of the same name replaces it.
void read_node_data(MshReader& in, Reading& r) {
  if (in.binary()) in.fail("$NodeData in a binary file is not read; save the mesh as ASCII (gmsh -format msh41)");
  const std::int64_t strings = in.int_value("$NodeData: number of string tags", 0, 100);
  std::string name;
  in.line();
  for (std::int64_t k = 0; k < strings; ++k) {
    std::string l = in.line();
    if (k > 0) continue;
    l.erase(std::remove(l.begin(), l.end(), '"'), l.end());
    name = l;
  }
  if (name.empty()) in.fail("$NodeData has no name (its first string tag)");
  const std::int64_t reals = in.int_value("$NodeData: number of real tags", 0, 100);
  for (std::int64_t k = 0; k < reals; ++k) in.real_value("$NodeData real tag");
  const std::int64_t ints = in.int_value("$NodeData: number of integer tags", 3, 100);
  in.int_value("$NodeData: time step", std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  const auto components = static_cast<int>(in.int_value("$NodeData: number of components", 1, 9));
  const std::uint64_t count = in.size_value("$NodeData: number of nodes", kMaxCount);
  for (std::int64_t k = 3; k < ints; ++k)
    in.int_value("$NodeData integer tag", std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  if (count != r.grid.points.size())
    in.fail(fmt::format("$NodeData \"{}\" has values for {} nodes; the mesh has {} (before $Nodes, or partial?)",
                        printable(name, 40), count, r.grid.points.size()));
  in.check_fits(count, 2.0 * (components + 1), "$NodeData");
  DataArray a;
  a.components = components;
  a.values.assign(count * static_cast<std::size_t>(components), std::nan(""));
  std::vector<bool> given(count, false);
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::uint64_t tag = in.size_value("$NodeData node tag", std::numeric_limits<std::uint64_t>::max());
    const auto it = r.point_of_tag.find(tag);
    if (it == r.point_of_tag.end())
      in.fail(fmt::format("$NodeData \"{}\": node {} is not in $Nodes", printable(name, 40), tag));
    const auto point = static_cast<std::size_t>(it->second);
    if (given[point]) in.fail(fmt::format("$NodeData \"{}\": node {} is given twice", printable(name, 40), tag));
    given[point] = true;
    for (int c = 0; c < components; ++c) a.values[point * components + c] = in.real_value("$NodeData value");
  }
  r.grid.point_data[name] = std::move(a);
}

}  // namespace

UnstructuredGrid read_gmsh(const std::filesystem::path& path) {
  MshReader in(read_file(path), path.string());
  Reading r;
  r.grid.cell_offsets.push_back(0);
  double version = 0.0;
  bool have_nodes = false, have_elements = false;
  while (const std::optional<std::string> name = in.section()) {
    if (*name == "MeshFormat") {
      version = in.real_value("$MeshFormat version");
      const std::int64_t file_type = in.int_value("$MeshFormat file type", 0, 1);
      const std::int64_t data_size = in.int_value("$MeshFormat data size", 1, 16);
      if (version != 4.1 && version != 2.2)
        in.fail(fmt::format("MSH version {} is not read; save as 4.1 or 2.2 (gmsh -format msh41)", version));
      if (file_type == 1) {
        if (version != 4.1) in.fail("binary MSH 2.2 is not read; save as 4.1 (gmsh -format msh41 -bin)");
        if (data_size != 8) in.fail(fmt::format("binary data size {} is not read; Gmsh writes 8", data_size));
        in.line();
        // The integer 1 in the writer's byte order tells whether to swap.
        in.set_binary(true, false);
        const auto one = in.int_value("$MeshFormat byte-order mark", std::numeric_limits<int>::min(),
                                      std::numeric_limits<int>::max());
        if (one != 1 && one != 0x01000000) in.fail("$MeshFormat: the byte-order mark is not 1");
        in.set_binary(true, one != 1);
      }
      in.expect_end("MeshFormat");
      continue;
    }
    if (version == 0.0) in.fail("the file does not start with $MeshFormat: not a Gmsh mesh");
    if (*name == "Entities" && version == 4.1) {
      read_entities(in, r);
    } else if (*name == "Nodes") {
      if (have_nodes) in.fail("a second $Nodes section");
      version == 4.1 ? read_nodes_41(in, r) : read_nodes_22(in, r);
      have_nodes = true;
    } else if (*name == "Elements") {
      if (!have_nodes) in.fail("$Elements comes before $Nodes");
      if (have_elements) in.fail("a second $Elements section");
      version == 4.1 ? read_elements_41(in, r) : read_elements_22(in, r);
      have_elements = true;
    } else if (*name == "NodeData") {
      if (!have_nodes) in.fail("$NodeData comes before $Nodes");
      read_node_data(in, r);
    } else {
      in.skip_section(*name);
      continue;
    }
    in.expect_end(*name);
  }
  if (version == 0.0) in.fail("the file does not start with $MeshFormat: not a Gmsh mesh");
  if (!have_nodes || !have_elements) in.fail("$Nodes or $Elements is missing");
  if (r.grid.cell_types.empty())
    in.fail("no volume elements (only points, lines or surfaces): mesh the volume (gmsh -3)");
  // Cells in the order of their element tags: MSH 4.1 groups them in blocks by entity and type,
  // and a mesh written with several materials must come back with its element ids.
  if (!std::is_sorted(r.cell_tag.begin(), r.cell_tag.end())) {
    std::vector<std::size_t> order(r.cell_tag.size());
    for (std::size_t c = 0; c < order.size(); ++c) order[c] = c;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return r.cell_tag[a] < r.cell_tag[b]; });
    UnstructuredGrid& g = r.grid;
    std::vector<std::uint8_t> types;
    std::vector<std::int64_t> offsets{0}, connectivity;
    std::vector<int> entities;
    types.reserve(order.size()), offsets.reserve(order.size() + 1), connectivity.reserve(g.connectivity.size());
    entities.reserve(order.size());
    for (std::size_t c : order) {
      types.push_back(g.cell_types[c]);
      connectivity.insert(connectivity.end(), g.connectivity.begin() + g.cell_offsets[c],
                          g.connectivity.begin() + g.cell_offsets[c + 1]);
      offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
      entities.push_back(r.cell_entity[c]);
    }
    g.cell_types = std::move(types), g.cell_offsets = std::move(offsets), g.connectivity = std::move(connectivity);
    r.cell_entity = std::move(entities);
  }
  // Physical volumes become material ids when the file has any.
  bool any_physical = false;
  for (int entity : r.cell_entity) any_physical = any_physical || r.physical_of_volume.contains(entity);
  if (r.have_entities && any_physical) {
    DataArray& labels = r.grid.cell_data["material_id"];
    labels.values.reserve(r.cell_entity.size());
    for (int entity : r.cell_entity) {
      const auto it = r.physical_of_volume.find(entity);
      labels.values.push_back(it == r.physical_of_volume.end() ? 0.0 : double(it->second));
    }
  }
  return std::move(r.grid);
}

void write_gmsh(const std::filesystem::path& path, const UnstructuredGrid& grid) {
  // Cells grouped by (material, type): one entity block each.
  std::vector<int> materials(grid.num_cells(), 0);
  const auto labels = grid.cell_data.find("material_id");
  const bool labelled = labels != grid.cell_data.end() && labels->second.values.size() == grid.num_cells();
  if (labelled)
    for (std::size_t c = 0; c < grid.num_cells(); ++c) {
      // Gmsh's physical tags are positive: material 0 is written without one, which reads back as 0.
      const double v = labels->second.values[c];
      if (!(v >= 0.0 && v <= double(std::numeric_limits<int>::max())))
        throw InputError(
            fmt::format("{}: cell {} has material_id {}; Gmsh's physical tags are whole numbers from 1 "
                        "(0 is written as no physical group)",
                        path.string(), c, v));
      materials[c] = static_cast<int>(std::lround(v));
    }
  std::vector<int> distinct = materials;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  const auto entity_of = [&](int material) {
    return static_cast<int>(std::lower_bound(distinct.begin(), distinct.end(), material) - distinct.begin()) + 1;
  };
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  if (!grid.points.empty()) {
    lo = hi = grid.points.front();
    for (const Vec3& p : grid.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  std::string out = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n";
  out += fmt::format("0 0 0 {}\n", distinct.size());
  for (std::size_t v = 0; v < distinct.size(); ++v) {
    out += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}", v + 1, lo.x(), lo.y(), lo.z(), hi.x(),
                       hi.y(), hi.z());
    out += labelled && distinct[v] > 0 ? fmt::format(" 1 {} 0\n", distinct[v]) : std::string(" 0 0\n");
  }
  out += "$EndEntities\n$Nodes\n";
  const std::size_t n = grid.points.size();
  out += fmt::format("1 {} {} {}\n3 1 0 {}\n", n, n > 0 ? 1 : 0, n, n);
  for (std::size_t k = 0; k < n; ++k) out += fmt::format("{}\n", k + 1);
  for (const Vec3& p : grid.points) out += fmt::format("{:.17g} {:.17g} {:.17g}\n", p.x(), p.y(), p.z());
  out += "$EndNodes\n$Elements\n";
  std::map<std::pair<int, int>, std::vector<std::size_t>> blocks;  // (entity, Gmsh type) -> cells
  for (std::size_t c = 0; c < grid.num_cells(); ++c) {
    const VolumeType* type = volume_type_of_vtk(grid.cell_types[c]);
    if (!type)
      throw InputError(
          fmt::format("{}: cell {} has VTK type {}, which is not one of Gmsh's volume elements here "
                      "(10, 24, 12, 13, 14)",
                      path.string(), c, grid.cell_types[c]));
    if (grid.cell_offsets[c + 1] - grid.cell_offsets[c] != type->nodes)
      throw InputError(fmt::format("{}: cell {} of VTK type {} has {} nodes, expected {}", path.string(), c,
                                   grid.cell_types[c], grid.cell_offsets[c + 1] - grid.cell_offsets[c], type->nodes));
    blocks[{entity_of(materials[c]), type->gmsh}].push_back(c);
  }
  out += fmt::format("{} {} {} {}\n", blocks.size(), grid.num_cells(), grid.num_cells() > 0 ? 1 : 0, grid.num_cells());
  for (const auto& [key, cells] : blocks) {
    const VolumeType& type = *volume_type(key.second);
    out += fmt::format("3 {} {} {}\n", key.first, type.gmsh, cells.size());
    for (std::size_t c : cells) {
      // Gmsh node g is VTK node k where gmsh_node[k] == g.
      std::array<std::int64_t, 10> gmsh{};
      for (int k = 0; k < type.nodes; ++k)
        gmsh[static_cast<std::size_t>(type.gmsh_node[static_cast<std::size_t>(k)])] =
            grid.connectivity[static_cast<std::size_t>(grid.cell_offsets[c] + k)];
      out += fmt::format("{}", c + 1);
      for (int g = 0; g < type.nodes; ++g) out += fmt::format(" {}", gmsh[static_cast<std::size_t>(g)] + 1);
      out += '\n';
    }
  }
  out += "$EndElements\n";
  for (const auto& [name, a] : grid.point_data) {
    if (a.num_tuples() != n) continue;
    out += fmt::format("$NodeData\n1\n\"{}\"\n1\n0\n3\n0\n{}\n{}\n", name, a.components, n);
    for (std::size_t k = 0; k < n; ++k) {
      out += fmt::format("{}", k + 1);
      for (int c = 0; c < a.components; ++c) out += fmt::format(" {:.17g}", a.values[k * a.components + c]);
      out += '\n';
    }
    out += "$EndNodeData\n";
  }
  write_file_atomically(path, out);
}

}  // namespace warpslice
