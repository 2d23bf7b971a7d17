#include "warpslice/tetgen/tetrahedralize.hpp"

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <set>
#include <string>

#include <fmt/format.h>
#include <tetgen.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/memory_budget.hpp"

namespace warpslice {
namespace {

void validate(const PiecewiseLinearComplex& plc, const TetgenOptions& options) {
  if (plc.points.size() < 4)
    throw InputError(fmt::format("tetrahedralize: {} points, need at least 4", plc.points.size()));
  if (plc.facets.size() < 4)
    throw InputError(fmt::format("tetrahedralize: {} facets, need at least 4", plc.facets.size()));
  for (std::size_t p = 0; p < plc.points.size(); ++p)
    if (!plc.points[p].allFinite()) throw InputError(fmt::format("tetrahedralize: point {} is not finite", p));
  for (std::size_t f = 0; f < plc.facets.size(); ++f) {
    if (plc.facets[f].polygons.empty()) throw InputError(fmt::format("tetrahedralize: facet {} has no polygon", f));
    for (const auto& polygon : plc.facets[f].polygons) {
      std::set<std::int32_t> distinct(polygon.begin(), polygon.end());
      if (polygon.empty() || distinct.size() != polygon.size())
        throw InputError(fmt::format("tetrahedralize: facet {} has an empty polygon or one with a repeated vertex", f));
      for (std::int32_t v : polygon)
        if (v < 0 || v >= static_cast<std::int32_t>(plc.points.size()))
          throw InputError(fmt::format("tetrahedralize: facet {} refers to point {}, but point ids run from 0 to {}", f,
                                       v, plc.points.size() - 1));
    }
  }
  for (const auto& r : plc.regions)
    if (!r.seed.allFinite()) throw InputError("tetrahedralize: a region seed is not finite");
  if (!(options.max_radius_edge_ratio >= 1.0) || !std::isfinite(options.max_radius_edge_ratio) ||
      !(options.max_volume >= 0.0) || !std::isfinite(options.max_volume))
    throw InputError(
        "tetrahedralize: the quality bound must be a finite number >= 1 and the volume bound a finite "
        "number >= 0");
  if (options.max_volume > 0.0) {
    // The volume bound alone fixes a floor on the element count: the enclosed volume (at most the
    // bounding box's) over the largest element volume; TetGen's quality refinement adds more.
    Vec3 lo = plc.points[0], hi = plc.points[0];
    for (const Vec3& p : plc.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const double box = (hi - lo).prod();
    const double tets = 0.5 * box / options.max_volume;
    constexpr double kBytesPerTet = 400.0;  // TetGen's own records and the streamed copy
    if (tets > 2e9)
      throw InputError(
          fmt::format("tetrahedralize: a largest element volume of {:.3g} mm^3 in {:.3g} mm^3 would "
                      "make more than {:.3g} tetrahedra, beyond the 2e9 a mesh can index; give a larger "
                      "--max-volume",
                      options.max_volume, box, tets));
    require_memory(tets * kBytesPerTet,
                   fmt::format("tetrahedralize: about {:.3g} tetrahedra (largest element volume {:.3g} mm^3 in {:.3g} "
                               "mm^3)",
                               tets, options.max_volume, box));
  }
}

void write_all(int fd, const void* data, std::size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n <= 0) _exit(3);
    p += n, bytes -= static_cast<std::size_t>(n);
  }
}

// Child process: run TetGen and stream counts, nodes, tets and labels to `fd`.
[[noreturn]] void run_tetgen(const PiecewiseLinearComplex& plc, const TetgenOptions& options, int fd) {
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(plc.points.size());
  in.pointlist = new REAL[3 * plc.points.size()];
  for (std::size_t p = 0; p < plc.points.size(); ++p)
    for (int a = 0; a < 3; ++a) in.pointlist[3 * p + a] = plc.points[p][a];
  in.numberoffacets = static_cast<int>(plc.facets.size());
  in.facetlist = new tetgenio::facet[plc.facets.size()];
  for (std::size_t f = 0; f < plc.facets.size(); ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    facet.numberofpolygons = static_cast<int>(plc.facets[f].polygons.size());
    facet.polygonlist = new tetgenio::polygon[plc.facets[f].polygons.size()];
    facet.numberofholes = 0;
    facet.holelist = nullptr;
    for (std::size_t k = 0; k < plc.facets[f].polygons.size(); ++k) {
      const auto& source = plc.facets[f].polygons[k];
      facet.polygonlist[k].numberofvertices = static_cast<int>(source.size());
      facet.polygonlist[k].vertexlist = new int[source.size()];
      for (std::size_t v = 0; v < source.size(); ++v) facet.polygonlist[k].vertexlist[v] = source[v];
    }
  }
  if (!plc.regions.empty()) {
    in.numberofregions = static_cast<int>(plc.regions.size());
    in.regionlist = new REAL[5 * plc.regions.size()];
    for (std::size_t r = 0; r < plc.regions.size(); ++r) {
      for (int a = 0; a < 3; ++a) in.regionlist[5 * r + a] = plc.regions[r].seed[a];
      in.regionlist[5 * r + 3] = plc.regions[r].label;
      in.regionlist[5 * r + 4] = -1.0;
    }
  }
  std::string switches = fmt::format("pq{:.3f}", options.max_radius_edge_ratio);
  if (options.max_volume > 0.0) switches += fmt::format("a{:.6g}", options.max_volume);
  if (options.quadratic) switches += "o2";
  if (!plc.regions.empty()) switches += "A";
  switches += "Q";
  try {
    tetrahedralize(switches.data(), &in, &out);
  } catch (...) {
    _exit(2);
  }
  const std::int64_t counts[4] = {out.numberofpoints, out.numberoftetrahedra, out.numberoftetrahedronattributes,
                                  out.numberofcorners};
  write_all(fd, counts, sizeof counts);
  write_all(fd, out.pointlist, sizeof(REAL) * 3 * static_cast<std::size_t>(out.numberofpoints));
  write_all(
      fd, out.tetrahedronlist,
      sizeof(int) * static_cast<std::size_t>(out.numberofcorners) * static_cast<std::size_t>(out.numberoftetrahedra));
  for (int e = 0; e < out.numberoftetrahedra; ++e) {
    const std::int32_t label =
        counts[2] > 0 ? static_cast<std::int32_t>(out.tetrahedronattributelist[e * counts[2]]) : 0;
    write_all(fd, &label, sizeof label);
  }
  ::close(fd);
  _exit(0);
}

// TetGen's -o2 puts the mid-edge nodes of edges (2,3), (0,3), (0,1), (1,2), (1,3), (0,2) in
// positions 4 to 9; VTK wants (0,1), (1,2), (0,2), (0,3), (1,3), (2,3). Each is checked to sit at
// the middle of its edge, so that a different TetGen cannot renumber silently.
Mesh quadratic_mesh(std::vector<Vec3> nodes, const std::vector<int>& tets) {
  constexpr std::array<int, 6> kTetgenSlotOfVtkEdge{6, 7, 9, 5, 8, 4};
  constexpr std::array<std::array<int, 2>, 6> kVtkEdges{{{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}}};
  const std::size_t count = tets.size() / 10;
  std::vector<std::int32_t> connectivity(tets.size());
  for (std::size_t e = 0; e < count; ++e) {
    const int* t = &tets[10 * e];
    std::int32_t* c = &connectivity[10 * e];
    for (int k = 0; k < 4; ++k) c[k] = t[k];
    for (int edge = 0; edge < 6; ++edge) c[4 + edge] = t[kTetgenSlotOfVtkEdge[edge]];
    if (std::any_of(c, c + 10, [&](std::int32_t n) { return n < 0 || static_cast<std::size_t>(n) >= nodes.size(); }))
      continue;  // the Mesh constructor names it
    for (int edge = 0; edge < 6; ++edge) {
      const Vec3& a = nodes[c[kVtkEdges[edge][0]]];
      const Vec3& b = nodes[c[kVtkEdges[edge][1]]];
      if ((nodes[c[4 + edge]] - 0.5 * (a + b)).norm() > 1e-9 * (a - b).norm())
        throw InputError(
            fmt::format("tetrahedralize: TetGen's 10-node tet {} has a mid-edge node off the middle of "
                        "edge ({}, {}): its node order is not the one expected",
                        e, kVtkEdges[edge][0], kVtkEdges[edge][1]));
    }
  }
  return Mesh(std::move(nodes), ElementType::Tet10, std::move(connectivity), "TetGen output");
}

bool read_all(int fd, void* data, std::size_t bytes) {
  char* p = static_cast<char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::read(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n, bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

Mesh tetrahedralize(const PiecewiseLinearComplex& plc, const TetgenOptions& options) {
  validate(plc, options);
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0)
    throw IoError(fmt::format("tetrahedralize: cannot create a pipe: {}", std::strerror(errno)));
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(pipe_fds[0]), ::close(pipe_fds[1]);
    throw IoError(fmt::format("tetrahedralize: cannot start TetGen's process: {}", std::strerror(errno)));
  }
  if (child == 0) {
    ::close(pipe_fds[0]);
    run_tetgen(plc, options, pipe_fds[1]);
  }
  ::close(pipe_fds[1]);
  // The child writes nothing until TetGen is done: wait for its first bytes, reporting the time.
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    pollfd ready{pipe_fds[0], POLLIN, 0};
    const int n = ::poll(&ready, 1, 500);
    if (n > 0 || (n < 0 && errno != EINTR)) break;
    if (options.waiting)
      options.waiting(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::int64_t counts[4] = {0, 0, 0, 0};
  std::vector<double> points;
  std::vector<int> tets;
  std::vector<std::int32_t> labels;
  const std::int64_t corners = options.quadratic ? 10 : 4;
  bool complete = read_all(pipe_fds[0], counts, sizeof counts) && counts[0] >= 4 && counts[1] >= 1 &&
                  counts[0] < (std::int64_t{1} << 31) && counts[1] < (std::int64_t{1} << 27) && counts[3] == corners;
  if (complete) {
    points.resize(3 * static_cast<std::size_t>(counts[0]));
    tets.resize(static_cast<std::size_t>(corners * counts[1]));
    labels.resize(static_cast<std::size_t>(counts[1]));
    complete = read_all(pipe_fds[0], points.data(), sizeof(double) * points.size()) &&
               read_all(pipe_fds[0], tets.data(), sizeof(int) * tets.size()) &&
               read_all(pipe_fds[0], labels.data(), sizeof(std::int32_t) * labels.size());
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (!complete || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string why = WIFSIGNALED(status) ? fmt::format("crashed with signal {}", WTERMSIG(status))
                                                : fmt::format("exited with status {}", WEXITSTATUS(status));
    throw InputError(fmt::format("tetrahedralize: TetGen {} (self-intersecting or open surface?)", why));
  }
  std::vector<Vec3> nodes(static_cast<std::size_t>(counts[0]));
  for (std::size_t p = 0; p < nodes.size(); ++p) nodes[p] = {points[3 * p], points[3 * p + 1], points[3 * p + 2]};
  Mesh mesh = options.quadratic ? quadratic_mesh(std::move(nodes), tets) : [&] {
    std::vector<Mesh::Tet> elements(static_cast<std::size_t>(counts[1]));
    for (std::size_t e = 0; e < elements.size(); ++e)
      elements[e] = {tets[4 * e], tets[4 * e + 1], tets[4 * e + 2], tets[4 * e + 3]};
    return Mesh(std::move(nodes), std::move(elements), "TetGen output");
  }();
  if (!plc.regions.empty()) mesh.set_labels(std::move(labels), "TetGen output");
  return mesh;
}

Mesh tetrahedralize(const TriangleSurface& surface, const TetgenOptions& options) {
  PiecewiseLinearComplex plc;
  plc.points = surface.points;
  plc.facets.reserve(surface.triangles.size());
  for (const auto& t : surface.triangles) plc.facets.push_back({{{t[0], t[1], t[2]}}});
  try {
    return tetrahedralize(plc, options);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", surface.source, e.what()));
  }
}

}  // namespace warpslice
