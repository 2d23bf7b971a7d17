#include "warpslice/tetgen/tetrahedralize.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <set>
#include <string>

#include <fmt/format.h>
#include <tetgen.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

void validate(const PiecewiseLinearComplex& plc, const TetgenOptions& options) {
  if (plc.points.size() < 4) throw InputError(fmt::format("tetrahedralize: {} points, need at least 4", plc.points.size()));
  if (plc.facets.size() < 4) throw InputError(fmt::format("tetrahedralize: {} facets, need at least 4", plc.facets.size()));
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
          throw InputError(fmt::format("tetrahedralize: facet {} refers to point {}, but point ids run from 0 to {}",
                                       f, v, plc.points.size() - 1));
    }
  }
  for (const auto& r : plc.regions)
    if (!r.seed.allFinite()) throw InputError("tetrahedralize: a region seed is not finite");
  if (!(options.max_radius_edge_ratio >= 1.0) || !(options.max_volume >= 0.0))
    throw InputError("tetrahedralize: the quality bound must be at least 1 and the volume bound non-negative");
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
  if (!plc.regions.empty()) switches += "A";
  switches += "Q";
  try {
    tetrahedralize(switches.data(), &in, &out);
  } catch (...) {
    _exit(2);
  }
  const std::int64_t counts[3] = {out.numberofpoints, out.numberoftetrahedra, out.numberoftetrahedronattributes};
  write_all(fd, counts, sizeof counts);
  write_all(fd, out.pointlist, sizeof(REAL) * 3 * static_cast<std::size_t>(out.numberofpoints));
  write_all(fd, out.tetrahedronlist, sizeof(int) * 4 * static_cast<std::size_t>(out.numberoftetrahedra));
  for (int e = 0; e < out.numberoftetrahedra; ++e) {
    const std::int32_t label = counts[2] > 0
                                   ? static_cast<std::int32_t>(out.tetrahedronattributelist[e * counts[2]])
                                   : 0;
    write_all(fd, &label, sizeof label);
  }
  ::close(fd);
  _exit(0);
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
  if (::pipe(pipe_fds) != 0) throw IoError(fmt::format("tetrahedralize: cannot create a pipe: {}", std::strerror(errno)));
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
  std::int64_t counts[3] = {0, 0, 0};
  std::vector<double> points;
  std::vector<int> tets;
  std::vector<std::int32_t> labels;
  bool complete = read_all(pipe_fds[0], counts, sizeof counts) && counts[0] >= 4 && counts[1] >= 1 &&
                  counts[0] < (std::int64_t{1} << 31) && counts[1] < (std::int64_t{1} << 29);
  if (complete) {
    points.resize(3 * static_cast<std::size_t>(counts[0]));
    tets.resize(4 * static_cast<std::size_t>(counts[1]));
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
  std::vector<Mesh::Tet> elements(static_cast<std::size_t>(counts[1]));
  for (std::size_t e = 0; e < elements.size(); ++e)
    elements[e] = {tets[4 * e], tets[4 * e + 1], tets[4 * e + 2], tets[4 * e + 3]};
  Mesh mesh(std::move(nodes), std::move(elements), "TetGen output");
  if (!plc.regions.empty()) mesh.set_labels(std::move(labels), "TetGen output");
  return mesh;
}

}  // namespace warpslice
