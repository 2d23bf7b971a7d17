#include "warpslice/core/io/surface_file.hpp"

#include <algorithm>
#include <cctype>
#include <map>

#include <fmt/format.h>
// OpenMesh's IO header must come before its mesh headers (it registers the readers).
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "warpslice/core/error.hpp"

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
        throw InputError(fmt::format("{}: edge {}-{} is used twice in the same direction (triangles {} and {}): the "
                                     "surface is not consistently oriented or not manifold",
                                     file, edge.first, edge.second, directed.at(edge), t));
      directed[edge] = t;
    }
  }
  for (const auto& [edge, t] : directed)
    if (!directed.count({edge.second, edge.first})) {
      const Vec3& p = s.points[edge.first];
      throw InputError(fmt::format("{}: the surface is not closed: edge {}-{} (at {:.6g}, {:.6g}, {:.6g}) bounds only "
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

TriangleSurface read_surface_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string ext = lower_extension(path);
  if (ext != ".stl" && ext != ".obj" && ext != ".off" && ext != ".ply")
    throw InputError(fmt::format("{}: unknown surface format '{}': use .stl, .obj, .off or .ply", file, ext));
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) throw IoError(fmt::format("{}: cannot open: no such file", file));
  SurfaceMesh mesh;
  {
    const QuietOpenMesh quiet;
    OpenMesh::IO::Options options;
    const bool ok = OpenMesh::IO::read_mesh(mesh, file, options);
    if (!ok || mesh.n_faces() == 0)
      throw InputError(fmt::format("{}: not a readable {} surface (OpenMesh found no faces)", file, ext.substr(1)));
  }
  TriangleSurface surface;
  surface.source = file;
  surface.points.reserve(mesh.n_vertices());
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    surface.points.emplace_back(p[0], p[1], p[2]);
  }
  for (const auto f : mesh.faces()) {
    std::vector<std::int32_t> polygon;
    for (const auto v : mesh.fv_range(f)) polygon.push_back(v.idx());
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) surface.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
  }
  if (surface.points.size() < 4 || surface.triangles.size() < 4)
    throw InputError(fmt::format("{}: {} points and {} triangles cannot bound a volume", file, surface.points.size(),
                                 surface.triangles.size()));
  check_closed(surface);
  return surface;
}

}  // namespace warpslice
