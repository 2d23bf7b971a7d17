#include "warpslice/meshing/surface_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include <fmt/format.h>
// OpenMesh's IO header must come before its mesh headers (it registers the readers).
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "warpslice/core/error.hpp"
#include "warpslice/core/isolated_call.hpp"
#include "warpslice/core/memory_budget.hpp"
#include "warpslice/core/number_token.hpp"

namespace warpslice {
namespace {

using SurfaceMesh = OpenMesh::PolyMesh_ArrayKernelT<OpenMesh::DefaultTraitsDouble>;

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

// OpenMesh reports faces it cannot add (non-manifold ones, and ones oriented against their
// neighbours) on its error stream, and skips them; the checks below find the hole they leave and
// say so in one message instead.
class QuietOpenMesh {
 public:
  QuietOpenMesh() : m_was_enabled(omerr().is_enabled()) { omerr().disable(); }
  ~QuietOpenMesh() {
    if (m_was_enabled) omerr().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  bool m_was_enabled;
};

std::int64_t whole_count(const std::string& token, const std::string& file, const char* what) {
  std::size_t used = 0;
  long long v = -1;
  try {
    v = std::stoll(token, &used, 10);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != token.size() || v < 0 || v > (std::int64_t{1} << 31))
    throw InputError(
        fmt::format("{}: the {} \"{}\" is not a whole number from 0 to 2^31", file, what, printable(token, 30)));
  return v;
}

// OpenMesh trusts what a file's header announces: a PLY header that never ends makes it read for
// ever, and a vertex count of 4e9 makes it allocate before it reads. The counts are checked here
// against the bytes the file has, before OpenMesh sees it. Returns whether the file is text.
bool check_declared_sizes(const std::filesystem::path& path, const std::string& ext, const std::string& file) {
  std::error_code error;
  const double size = static_cast<double>(std::filesystem::file_size(path, error));
  if (error) throw IoError(fmt::format("{}: cannot read its size: {}", file, error.message()));
  std::ifstream in(path, std::ios::binary);
  std::string head(static_cast<std::size_t>(std::min(size, 65536.0)), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  std::istringstream lines(head);
  double vertices = 0.0, faces = 0.0, least_bytes = 0.0;
  bool is_text = true;
  if (ext == ".ply") {
    std::string line;
    std::getline(lines, line);
    if (line != "ply" && line != "ply\r")
      throw InputError(fmt::format("{}: not a PLY file (the first line is not \"ply\")", file));
    // OpenMesh's PLY reader crashes on headers it does not expect (a format line it cannot parse,
    // a misspelt keyword): the header is checked line by line against the PLY grammar first.
    static const std::set<std::string> kTypes = {"char",  "uchar",  "short",   "ushort", "int",   "uint",
                                                 "float", "double", "int8",    "uint8",  "int16", "uint16",
                                                 "int32", "uint32", "float32", "float64"};
    bool ended = false, binary = false, have_format = false, in_element = false;
    std::set<std::string> vertex_properties;
    std::string element;
    double properties = 0.0, count = 0.0;
    int line_number = 1;
    const auto close_element = [&] { least_bytes += count * std::max(1.0, properties) * (binary ? 1.0 : 2.0); };
    const auto bad_line = [&](const std::string& text, const char* why) {
      return InputError(fmt::format("{}: PLY header line {} \"{}\": {}", file, line_number, printable(text, 60), why));
    };
    while (std::getline(lines, line)) {
      ++line_number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream words(line);
      std::vector<std::string> w;
      for (std::string word; words >> word;) w.push_back(word);
      if (w.empty()) throw bad_line(line, "an empty line");
      const std::string& keyword = w[0];
      if (keyword == "comment" || keyword == "obj_info") continue;
      if (keyword == "format") {
        if (have_format || in_element || w.size() != 3 || w[2] != "1.0" ||
            (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
          throw bad_line(
              line, "expected one \"format ascii|binary_little_endian|binary_big_endian 1.0\" before the elements");
        have_format = true;
        binary = w[1] != "ascii";
      } else if (keyword == "element") {
        if (!have_format || w.size() != 3)
          throw bad_line(line, "expected \"element NAME COUNT\" after the format line");
        close_element();
        count = static_cast<double>(whole_count(w[2], file, "PLY element count"));
        properties = 0.0;
        element = w[1];
        in_element = true;
        if (element == "vertex") vertices = count;
        if (element == "face") faces = count;
      } else if (keyword == "property") {
        const bool list = w.size() == 5 && w[1] == "list" && kTypes.count(w[2]) && kTypes.count(w[3]);
        if (!in_element || !(list || (w.size() == 3 && kTypes.count(w[1]))))
          throw bad_line(line, "expected \"property TYPE NAME\" or \"property list TYPE TYPE NAME\" inside an element");
        if (element == "vertex") vertex_properties.insert(w.back());
        properties += 1.0;
      } else if (keyword == "end_header") {
        if (w.size() != 1) throw bad_line(line, "end_header stands alone");
        ended = true;
        break;
      } else {
        throw bad_line(line, "not a PLY header keyword (format, element, property, comment, obj_info, end_header)");
      }
    }
    if (ended && !(vertex_properties.count("x") && vertex_properties.count("y") && vertex_properties.count("z")))
      throw InputError(fmt::format("{}: the PLY header has no vertex element with properties x, y and z", file));
    if (!ended)
      throw InputError(
          fmt::format("{}: the PLY header has no end_header line in its first {} bytes", file, head.size()));
    close_element();
    is_text = !binary;
    const auto header_end = lines.tellg();
    if (header_end > 0) least_bytes += static_cast<double>(header_end);
  } else if (ext == ".off") {
    const auto header_end = head.find('\n');
    const std::string header = head.substr(0, header_end);
    if (header.find("OFF") == std::string::npos)
      throw InputError(fmt::format("{}: not an OFF file (no OFF keyword first)", file));
    if (header.find("BINARY") != std::string::npos) {
      is_text = false;
      // OpenMesh's binary OFF: the counts are 32-bit integers right after the header line. The
      // byte order is not fixed, so the smaller reading bounds what the file must hold.
      if (header_end == std::string::npos || head.size() < header_end + 1 + 8)
        throw InputError(fmt::format("{}: a binary OFF file ends before its vertex and face counts", file));
      const auto count_at = [&](std::size_t k) {
        std::uint32_t v = 0;
        std::memcpy(&v, head.data() + header_end + 1 + 4 * k, 4);
        const std::uint32_t swapped = (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
        return static_cast<double>(std::min(v, swapped));
      };
      vertices = count_at(0);
      faces = count_at(1);
      least_bytes = vertices * 12.0 + faces * 16.0;
    } else {
      lines.seekg(static_cast<std::streamoff>(header_end == std::string::npos ? head.size() : header_end + 1));
      // The counts, past comment lines; a stream that ends first leaves them empty (an error below).
      const auto next_word = [&] {
        std::string w;
        while (lines >> w && w[0] == '#') lines.ignore(1 << 20, '\n');
        return lines ? w : std::string();
      };
      // "OFF 8 6 12" on one line is allowed too.
      std::istringstream same_line(header);
      std::string keyword, v, f;
      same_line >> keyword >> v >> f;
      if (v.empty()) v = next_word();
      if (f.empty()) f = next_word();
      vertices = static_cast<double>(whole_count(v, file, "OFF vertex count"));
      faces = static_cast<double>(whole_count(f, file, "OFF face count"));
      least_bytes = vertices * 6.0 + faces * 8.0;
    }
  } else if (ext == ".stl") {
    // As OpenMesh decides: a file whose size is 84 + 50 x its triangle count is binary; else it
    // must be ASCII ("solid" first, in any case, after white space).
    std::uint32_t triangles = 0;
    if (size >= 84.0) std::memcpy(&triangles, head.data() + 80, 4);
    const bool binary = size >= 84.0 && 84.0 + 50.0 * triangles == size;
    std::string start = head.substr(std::min(head.size(), head.find_first_not_of(" \t\r\n\xef\xbb\xbf")), 5);
    for (char& c : start) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (binary) {
      is_text = false;
      faces = triangles;
      vertices = 3.0 * triangles;
    } else if (start != "solid") {
      if (size < 84.0)
        throw InputError(fmt::format("{}: a binary STL file has at least 84 bytes; this one has {}", file, size));
      throw InputError(
          fmt::format("{}: not ASCII STL (no \"solid\" first), and as binary STL its header announces {} "
                      "triangles ({} bytes) but the file has {} bytes",
                      file, triangles, 84.0 + 50.0 * triangles, size));
    }
  }
  if (least_bytes > size)
    throw InputError(
        fmt::format("{}: the header announces {:.0f} vertices and {:.0f} faces, more than its {:.0f} bytes "
                    "can hold",
                    file, vertices, faces, size));
  require_memory(200.0 * (vertices + faces),
                 fmt::format("{}: {:.0f} vertices and {:.0f} faces", file, vertices, faces));
  return is_text;
}

// OpenMesh's text readers read coordinates with C++ streams, which stop at "nan" or "inf": the
// vertex is dropped or cut short, and what follows reads as a hole, no faces or an allocation
// without bound. A text surface's coordinates are read here first, so that such a file is refused
// for what is wrong with it. (The header is already known to be sound: check_declared_sizes.)
class CoordinateCheck {
 public:
  CoordinateCheck(const std::filesystem::path& path, std::string file)
      : m_in(path, std::ios::binary), m_file(std::move(file)) {}

  /// OBJ ("v") and ASCII STL ("vertex"): every line whose first word is `keyword` has x, y, z next.
  void keyword_lines(const std::string& keyword) {
    std::vector<std::string> words;
    while (next_line(words))
      if (!words.empty() && words[0] == keyword) coordinates(words, {1, 2, 3});
  }

  /// ASCII OFF: a header line (the counts on it or on the next line), then one line per vertex.
  void off() {
    std::vector<std::string> words;
    if (!next_content_line(words)) return;
    if (words.size() < 2 && !next_content_line(words)) return;
    const std::size_t count_at = words.size() >= 4 ? 1 : 0;  // "OFF 8 6 12" on one line
    if (words.size() <= count_at) return;
    const std::int64_t vertices = whole_count(words[count_at], m_file, "OFF vertex count");
    for (std::int64_t v = 0; v < vertices && next_content_line(words); ++v) coordinates(words, {0, 1, 2});
  }

  /// ASCII PLY: the vertex element's lines, after those of the elements before it.
  void ply() {
    std::vector<std::string> words;
    std::int64_t before = 0, vertices = 0;
    std::array<std::size_t, 3> xyz{};
    std::size_t property = 0;
    bool in_vertex = false, seen_vertex = false, lists_in_vertex = false;
    while (next_line(words) && !(words.size() == 1 && words[0] == "end_header")) {
      if (words.size() == 3 && words[0] == "element") {
        in_vertex = words[1] == "vertex" && !seen_vertex;
        seen_vertex = seen_vertex || in_vertex;
        property = 0;
        const std::int64_t count = whole_count(words[2], m_file, "PLY element count");
        if (in_vertex) vertices = count;
        if (!seen_vertex) before += count;
      } else if (words.size() >= 3 && words[0] == "property") {
        if (in_vertex) {
          lists_in_vertex = lists_in_vertex || words[1] == "list";
          for (std::size_t axis = 0; axis < 3; ++axis)
            if (words.back() == std::string(1, "xyz"[axis])) xyz[axis] = property;
        }
        ++property;
      }
    }
    if (lists_in_vertex) return;  // a vertex's words are not at fixed places: OpenMesh's check stands
    for (std::int64_t k = 0; k < before && next_line(words); ++k) {
    }
    for (std::int64_t v = 0; v < vertices && next_line(words); ++v) coordinates(words, xyz);
  }

 private:
  bool next_line(std::vector<std::string>& words) {
    std::string line;
    if (!std::getline(m_in, line)) return false;
    ++m_line;
    words.clear();
    std::istringstream split(line);
    for (std::string w; split >> w;) words.push_back(w);
    return true;
  }
  bool next_content_line(std::vector<std::string>& words) {  // OFF: past blank and comment lines
    while (next_line(words))
      if (!words.empty() && words[0][0] != '#') return true;
    return false;
  }
  void coordinates(const std::vector<std::string>& words, const std::array<std::size_t, 3>& at) const {
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const std::string token = at[axis] < words.size() ? words[at[axis]] : std::string();
      const std::optional<double> v = number_token(token);
      if (!v)
        throw InputError(fmt::format("{}: line {}: the vertex's {} coordinate \"{}\" is not a number", m_file, m_line,
                                     "xyz"[axis], printable(token, 30)));
      if (!std::isfinite(*v))
        throw InputError(fmt::format("{}: line {}: the vertex's {} coordinate \"{}\" is not a finite number", m_file,
                                     m_line, "xyz"[axis], printable(token, 30)));
    }
  }

  std::ifstream m_in;
  std::string m_file;
  std::size_t m_line = 0;
};

void check_text_coordinates(const std::filesystem::path& path, const std::string& ext, const std::string& file) {
  CoordinateCheck check(path, file);
  if (ext == ".obj") check.keyword_lines("v");
  if (ext == ".stl") check.keyword_lines("vertex");
  if (ext == ".off") check.off();
  if (ext == ".ply") check.ply();
}

void check_closed(const TriangleSurface& s) {
  const std::string& file = s.source;
  for (std::size_t p = 0; p < s.points.size(); ++p)
    if (!s.points[p].allFinite()) throw InputError(fmt::format("{}: point {} is not finite", file, p));
  double extent = 0.0;
  for (const Vec3& p : s.points) extent = std::max(extent, p.cwiseAbs().maxCoeff());
  // Directed edge (a, b) -> the triangle that has it. On a closed, consistently oriented surface
  // each directed edge belongs to one triangle and its reverse to one other.
  std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> directed;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    const Vec3 &a = s.points[tri[0]], &b = s.points[tri[1]], &c = s.points[tri[2]];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    if (!((b - a).cross(c - a).norm() > 1e-12 * longest * longest) || longest <= 1e-12 * extent)
      throw InputError(fmt::format("{}: triangle {} (points {}, {}, {}) has no area", file, t, tri[0], tri[1], tri[2]));
    for (int k = 0; k < 3; ++k) {
      const auto edge = std::pair{tri[k], tri[(k + 1) % 3]};
      if (directed.count(edge))
        throw InputError(
            fmt::format("{}: edge {}-{} is used twice in the same direction (triangles {} and {}): the "
                        "surface is not consistently oriented or not manifold",
                        file, edge.first, edge.second, directed.at(edge), t));
      directed[edge] = t;
    }
  }
  for (const auto& [edge, t] : directed)
    if (!directed.count({edge.second, edge.first})) {
      const Vec3& p = s.points[edge.first];
      throw InputError(fmt::format(
          "{}: the surface is not closed: edge {}-{} (at {:.6g}, {:.6g}, {:.6g}) bounds only "
          "triangle {} (a hole, or faces OpenMesh dropped: non-manifold, or oriented against their neighbours)",
          file, edge.first, edge.second, p.x(), p.y(), p.z(), t));
    }
  const double volume = enclosed_volume(s);
  if (!(std::abs(volume) > 1e-12 * extent * extent * extent))
    throw InputError(fmt::format("{}: the surface encloses no volume", file));
}

}  // namespace

double enclosed_volume(const TriangleSurface& surface) {
  double six_volume = 0.0;
  for (const auto& t : surface.triangles)
    six_volume += surface.points[t[0]].dot(surface.points[t[1]].cross(surface.points[t[2]]));
  return six_volume / 6.0;
}

TriangleSurface read_surface_file(const std::filesystem::path& path, const IsolationLimits& limits) {
  const std::string file = path.string();
  const std::string ext = lower_extension(path);
  if (ext != ".stl" && ext != ".obj" && ext != ".off" && ext != ".ply")
    throw InputError(fmt::format("{}: unknown surface format '{}': use .stl, .obj, .off or .ply", file, ext));
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw IoError(fmt::format("{}: cannot open: no such file", file));
  if (!std::filesystem::is_regular_file(std::filesystem::status(path, error)))
    throw InputError(fmt::format("{}: not a regular file", file));
  if (check_declared_sizes(path, ext, file)) check_text_coordinates(path, ext, file);
  // OpenMesh runs in a child process, bounded in time and memory: some malformed files crash
  // it, make it loop or make it allocate without bound, and the checks above cannot foresee all.
  const std::string packed = call_isolated(
      [&] {
        SurfaceMesh mesh;
        const QuietOpenMesh quiet;
        OpenMesh::IO::Options options;
        if (!OpenMesh::IO::read_mesh(mesh, file, options) || mesh.n_faces() == 0)
          throw InputError(fmt::format("not a readable {} surface (OpenMesh found no faces)", ext.substr(1)));
        std::vector<double> points;
        std::vector<std::int32_t> triangles;
        points.reserve(3 * mesh.n_vertices());
        for (const auto v : mesh.vertices()) {
          const auto& p = mesh.point(v);
          points.insert(points.end(), {p[0], p[1], p[2]});
        }
        std::vector<std::int32_t> polygon;
        for (const auto f : mesh.faces()) {
          polygon.clear();
          for (const auto v : mesh.fv_range(f)) polygon.push_back(v.idx());
          for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
            triangles.insert(triangles.end(), {polygon[0], polygon[k], polygon[k + 1]});
        }
        const std::uint64_t counts[2] = {points.size() / 3, triangles.size() / 3};
        std::string bytes(reinterpret_cast<const char*>(counts), sizeof counts);
        bytes.append(reinterpret_cast<const char*>(points.data()), points.size() * sizeof(double));
        bytes.append(reinterpret_cast<const char*>(triangles.data()), triangles.size() * sizeof(std::int32_t));
        return bytes;
      },
      file, limits);
  std::uint64_t counts[2] = {0, 0};
  if (packed.size() >= sizeof counts) std::memcpy(counts, packed.data(), sizeof counts);
  if (packed.size() != sizeof counts + counts[0] * 3 * sizeof(double) + counts[1] * 3 * sizeof(std::int32_t))
    throw InputError(fmt::format("{}: the reader's answer is malformed", file));
  TriangleSurface surface;
  surface.source = file;
  surface.points.resize(counts[0]);
  surface.triangles.resize(counts[1]);
  const char* at = packed.data() + sizeof counts;
  for (auto& p : surface.points) {
    std::memcpy(p.data(), at, 3 * sizeof(double));
    at += 3 * sizeof(double);
  }
  for (auto& t : surface.triangles) {
    std::memcpy(t.data(), at, 3 * sizeof(std::int32_t));
    at += 3 * sizeof(std::int32_t);
    for (const std::int32_t id : t)
      if (id < 0 || static_cast<std::uint64_t>(id) >= counts[0])
        throw InputError(fmt::format("{}: a face refers to vertex {}, which the surface does not have", file, id));
  }
  if (surface.points.size() < 4 || surface.triangles.size() < 4)
    throw InputError(fmt::format("{}: {} points and {} triangles cannot bound a volume", file, surface.points.size(),
                                 surface.triangles.size()));
  check_closed(surface);
  return surface;
}

}  // namespace warpslice
