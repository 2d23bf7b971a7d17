#include "warpslice/core/slicer.hpp"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstring>
#include <limits>
#include <type_traits>

#include <fmt/format.h>

#include "span_kernels.hpp"
#include "warpslice/core/dcheck.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/parallel.hpp"
#include "warpslice/elements/certified_inverse_map.hpp"
#include "warpslice/elements/cross_section_marker.hpp"
#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/element_registry.hpp"
#include "warpslice/elements/jacobian_positivity.hpp"
#include "warpslice/elements/tet4.hpp"

namespace warpslice {
namespace {

// Zeroes the counts and empties the id lists but keeps their buffers, so that a warm frame with
// inverted or unresolved elements allocates nothing either (only the stats slice() returns copy them).
void reset_keeping_capacity(SliceStats& s) {
  std::vector<std::int32_t> inverted = std::move(s.first_inverted);
  std::vector<std::int64_t> unresolved = std::move(s.first_unresolved);
  inverted.clear();
  unresolved.clear();
  s = SliceStats{};
  s.first_inverted = std::move(inverted);
  s.first_unresolved = std::move(unresolved);
}

// A pixel whose reference coordinates leave the element by less than this (reference units)
// belongs to it: both elements sharing a face accept a pixel on it, so none is bounced back.
constexpr double kInsideTolerance = 1e-9;
// A pixel of a corner section moves across at most this many faces to the element that holds it.
constexpr int kMaxHops = 8;

// What the cut knows of a walked element besides its section.
constexpr std::uint8_t kInvertedSlot = 1;    // its map folds
constexpr std::uint8_t kHullSearchSlot = 2;  // its corner section may not hold all its pixels

// Per pixel of a row of per-pixel undeforming: no element holds it yet, one does, or one tried
// and could not map it back (flagged once no later span claims it).
constexpr std::uint8_t kFreePixel = 0, kClaimedPixel = 1, kUnresolvedClaim = 2;

// How the mesh's pixels map back: its type's way, and per pixel for a mixed mesh (which holds a
// hexahedron, wedge or pyramid, since 10-node tets mix with nothing).
PixelMapping pixel_mapping_of(const Mesh& mesh) {
  if (mesh.is_mixed()) return PixelMapping::PerPixel;
  return visit_element(mesh.element_type(), [](auto element) { return decltype(element)::kPixelMapping; });
}

// A pixel's search in an element of another type than its section's (a mixed mesh, across a
// face): the element's maps built for this one pixel, Newton from its centroid.
struct ElementStep {
  bool found = false;      // xi lies in the element: rest is its rest position
  std::int32_t next = -1;  // else the element beyond the face it left by, -1 on the boundary
  bool converged = true;   // false: the search gave up inside the element
  int iterations = 0;
  Vec3 rest;
};

template <class Element>
ElementStep step_in_element(const Mesh& mesh, std::span<const Vec3> deformed_nodes, std::int32_t element, const Vec3& p,
                            double tolerance_mm, double inside_tolerance) {
  const auto nodes = mesh.element_nodes(static_cast<std::size_t>(element));
  ElementNodes<Element> deformed, rest;
  for (int k = 0; k < Element::kNumNodes; ++k)
    deformed[k] = deformed_nodes[nodes[k]], rest[k] = mesh.rest_nodes()[nodes[k]];
  const PolynomialMap<Element> deformed_map(deformed), rest_map(rest);
  InverseNormHint hint;
  const CertifiedInverseResult c = certified_inverse_map<Element>(deformed_map, rest_map.derivative_bounds().sum(), p,
                                                                  Element::centroid(), tolerance_mm, hint);
  ElementStep step;
  step.iterations = c.iterations;
  Vec3 xi = c.xi;
  if (!c.certified || Element::exit_face(c.xi, inside_tolerance) >= 0) {
    const InverseMapResult r =
        inverse_map<Element>(deformed_map, element_detail::element_size<Element>(deformed), p, Element::centroid());
    step.iterations += r.iterations;
    if (!r.converged) {
      step.converged = false;
      return step;
    }
    xi = r.xi;
  }
  const int face = Element::exit_face(xi, inside_tolerance);
  if (face < 0) {
    step.found = true, step.rest = rest_map.point(xi);
    return step;
  }
  step.next = mesh.face_neighbor(element, face);
  return step;
}

// Rows of the image a frame hands to one thread at a time.
constexpr std::int64_t kRowChunk = 4;
// Walked elements whose cross-sections one thread builds at a time (about 0.1 ms of work). A
// smaller frame's cut stays on one thread, where its sections stay in the cache that the fill
// then reads: handing them between cores cost the demo frame more than a second thread saved.
constexpr std::int64_t kCutChunk = 1024;

// Column or row bound ceil(x), clamped to [lo, hi] first so that far-away geometry cannot overflow.
std::int64_t clamped_ceil(double x, std::int64_t lo, std::int64_t hi) {
  if (!(x > static_cast<double>(lo))) return lo;  // also catches NaN
  if (!(x < static_cast<double>(hi))) return hi;
  return static_cast<std::int64_t>(std::ceil(x));
}

// The three vertices of the polygon an affine map pixel -> index is fitted through: the triple of
// largest area, so that slivers cut near a corner stay well conditioned. It depends only on the
// polygon, so every volume's map of a section goes through the same vertices.
struct FitVertices {
  int a = 0, b = 0, c = 0;
  double area = 0.0;  // zero: no triple spans an area; b is then the vertex farthest from a
};

FitVertices fit_vertices(const CrossSection& s) {
  const int n = s.num_vertices;
  FitVertices best;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int c = b + 1; c < n; ++c) {
        const Vec2 e1 = s.vertices[b] - s.vertices[a];
        const Vec2 e2 = s.vertices[c] - s.vertices[a];
        const double area = std::abs(e1.x() * e2.y() - e1.y() * e2.x());
        if (area > best.area) best = {a, b, c, area};
      }
  if (best.area == 0.0) {
    // A zero-area section covers no pixel centre except by a tie on its own outline; map along
    // its longest extent so such a pixel still gets its exact rest position.
    const Vec2 x0 = s.vertices[0];
    for (int k = 1; k < n; ++k)
      if ((s.vertices[k] - x0).squaredNorm() > (s.vertices[best.b] - x0).squaredNorm()) best.b = k;
  }
  return best;
}

IndexMap fit_index_map(const CrossSection& s, const FitVertices& f,
                       const std::array<Vec3, CrossSection::kMaxVertices>& index) {
  IndexMap m;
  const Vec2 x0 = s.vertices[f.a];
  const Vec3 q0 = index[f.a];
  if (f.area > 0.0) {
    Eigen::Matrix2d pixel_edges;
    pixel_edges << s.vertices[f.b] - x0, s.vertices[f.c] - x0;
    Eigen::Matrix<double, 3, 2> index_edges;
    index_edges << index[f.b] - q0, index[f.c] - q0;
    const Eigen::Matrix<double, 3, 2> gradient = index_edges * pixel_edges.inverse();
    m.per_i = gradient.col(0);
    m.per_j = gradient.col(1);
  } else {
    const Vec2 d = s.vertices[f.b] - x0;
    const double d2 = d.squaredNorm();
    const Vec3 dq = index[f.b] - q0;
    m.per_i = d2 > 0 ? Vec3(dq * (d.x() / d2)) : Vec3::Zero();
    m.per_j = d2 > 0 ? Vec3(dq * (d.y() / d2)) : Vec3::Zero();
  }
  m.at_origin = q0 - x0.x() * m.per_i - x0.y() * m.per_j;
  return m;
}

// The outline edges of a polygon (CrossSection, HullSection), from their lower ends (horizontal
// edges cross no row), and its extent along the rows.
template <class Polygon>
void build_edges(Polygon& s) {
  s.x_min = s.x_max = s.vertices[0].x();
  for (int k = 1; k < s.num_vertices; ++k)
    s.x_min = std::min(s.x_min, s.vertices[k].x()), s.x_max = std::max(s.x_max, s.vertices[k].x());
  s.num_edges = 0;
  for (int k = 0; k < s.num_vertices; ++k) {
    const Vec2& p = s.vertices[k];
    const Vec2& q = s.vertices[(k + 1) % s.num_vertices];
    if (p.y() == q.y()) continue;
    const bool upward = p.y() < q.y();
    const Vec2& lower = upward ? p : q;
    const Vec2& upper = upward ? q : p;
    s.edges[s.num_edges++] = {lower.x(), lower.y(), upper.y(), (upper.x() - lower.x()) / (upper.y() - lower.y()),
                              upward ? 1 : -1};
  }
}

// ceil(x) for x already clamped to the int64 range.
std::int64_t fast_ceil(double x) {
  const auto i = static_cast<std::int64_t>(x);
  return i + (static_cast<double>(i) < x ? 1 : 0);
}

// Spans [begin, end) of row y covered by the polygon under the non-zero winding rule. Shared
// edges are stored identically in both sections (from their lower end), so both compute the same
// crossing and a pixel centre on the edge goes to exactly one of them. Edges cover rows
// lower.y <= y < upper.y; a pixel at exactly a crossing lies right of it.
template <class Polygon, class Emit>
void row_spans(const Polygon& s, double y, std::int64_t width, Emit&& emit) {
  struct Crossing {
    double x;
    int winding;
  };
  std::array<Crossing, Polygon::kMaxVertices> crossings;
  int count = 0;
  for (int k = 0; k < s.num_edges; ++k) {
    const CrossSection::Edge& e = s.edges[k];
    if (y < e.lower_y || y >= e.upper_y) continue;
    WS_DCHECK(count < Polygon::kMaxVertices);
    crossings[count++] = {e.lower_x + (y - e.lower_y) * e.dx_dy, e.winding};
  }
  const auto w = static_cast<double>(width);
  // Clamp first (NaN-safe) so that far-away geometry cannot overflow the conversion.
  const auto column = [w](double x) { return fast_ceil(x > 0.0 ? std::min(x, w) : 0.0); };
  if (count == 2) {  // the common case: a convex outline crossed twice, with opposite windings
    const std::int64_t a = column(crossings[0].x), b = column(crossings[1].x);
    if (a < b)
      emit(a, b);
    else if (b < a)
      emit(b, a);
    return;
  }
  for (int k = 1; k < count; ++k)  // insertion sort: a handful of crossings
    for (int l = k; l > 0 && crossings[l].x < crossings[l - 1].x; --l) std::swap(crossings[l], crossings[l - 1]);
  int winding = 0;
  for (int k = 0; k + 1 < count; ++k) {
    winding += crossings[k].winding;
    if (winding == 0) continue;
    const std::int64_t begin = column(crossings[k].x), end = column(crossings[k + 1].x);
    if (begin < end) emit(begin, end);
  }
}

// Convex hull of points, counter-clockwise, without collinear vertices (Andrew's monotone chain):
// the vertices of `hull`, which holds room for all the points.
template <class Polygon>
void convex_hull(std::array<Vec2, Polygon::kMaxVertices>& points, int count, Polygon& hull) {
  std::sort(points.begin(), points.begin() + count,
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  const auto turn = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::array<Vec2, 2 * Polygon::kMaxVertices> chain;
  int n = 0;
  for (int k = 0; k < count; ++k) {  // lower chain
    while (n >= 2 && turn(chain[n - 2], chain[n - 1], points[k]) <= 0.0) --n;
    chain[n++] = points[k];
  }
  for (int k = count - 2, lower = n + 1; k >= 0; --k) {  // upper chain
    while (n >= lower && turn(chain[n - 2], chain[n - 1], points[k]) <= 0.0) --n;
    chain[n++] = points[k];
  }
  hull.num_vertices = std::max(0, std::min(n - 1, Polygon::kMaxVertices));  // the last repeats the first
  std::copy_n(chain.begin(), hull.num_vertices, hull.vertices.begin());
}

// Row binning of polygons as CSR: polygons crossing row r are items[start[r] .. start[r + 1]).
// Returns the number of (polygon, row) pairs.
template <class Polygon>
std::int64_t bin_polygon_rows(std::span<const Polygon> polygons, std::int64_t width, std::int64_t height,
                              std::vector<std::int64_t>& start, std::vector<std::int32_t>& items,
                              std::vector<std::int64_t>& cursor) {
  start.assign(static_cast<std::size_t>(height + 1), 0);
  auto row_range = [&](const Polygon& s) -> std::pair<std::int64_t, std::int64_t> {
    double ylo = s.vertices[0].y(), yhi = ylo;
    for (int k = 1; k < s.num_vertices; ++k)
      ylo = std::min(ylo, s.vertices[k].y()), yhi = std::max(yhi, s.vertices[k].y());
    if (!(s.x_max > 0.0) || !(s.x_min <= static_cast<double>(width - 1))) return {0, 0};
    return {clamped_ceil(ylo, 0, height), clamped_ceil(yhi, 0, height)};
  };
  for (const Polygon& s : polygons) {
    const auto [r0, r1] = row_range(s);
    for (std::int64_t r = r0; r < r1; ++r) ++start[r + 1];
  }
  for (std::int64_t r = 0; r < height; ++r) start[r + 1] += start[r];
  items.resize(static_cast<std::size_t>(start[height]));
  cursor.assign(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < polygons.size(); ++k) {
    const auto [r0, r1] = row_range(polygons[k]);
    for (std::int64_t r = r0; r < r1; ++r) items[cursor[r]++] = static_cast<std::int32_t>(k);
  }
  return start[height];
}

// The spans of row `row` that the binned polygons cover, skipping polygons whose outline lies
// wholly outside the columns [x_begin, x_end).
template <class Polygon, class Visit>
void for_each_polygon_span(std::span<const Polygon> polygons, const std::vector<std::int64_t>& start,
                           const std::vector<std::int32_t>& items, std::int64_t row, std::int64_t width, Visit&& visit,
                           double x_begin, double x_end) {
  for (std::int64_t k = start[row]; k < start[row + 1]; ++k) {
    const std::int32_t index = items[k];
    WS_DCHECK(index >= 0 && static_cast<std::size_t>(index) < polygons.size());
    const Polygon& s = polygons[index];
    // Its pixels are the columns in [ceil(x_min), ceil(x_max)) at most.
    if (s.x_max < x_begin || s.x_min >= x_end) continue;
    row_spans(s, static_cast<double>(row), width, [&](std::int64_t begin, std::int64_t end) {
      WS_DCHECK(0 <= begin && begin < end && end <= width);
      visit(index, begin, end);
    });
  }
}

}  // namespace

Slicer::Slicer(const Mesh& mesh, const Volume& volume) : Slicer(mesh, std::vector<const Volume*>{&volume}) {}

Slicer::Slicer(const Mesh& mesh, std::vector<const Volume*> volumes)
    : m_mesh(mesh),
      m_pixel_mapping(pixel_mapping_of(mesh)),
      m_volumes(std::move(volumes)),
      m_node_visit(mesh.num_nodes(), 0),
      m_node_on_plane(mesh.num_nodes()),
      m_element_visit(mesh.num_elements(), 0) {
  if (m_volumes.empty() || std::find(m_volumes.begin(), m_volumes.end(), nullptr) != m_volumes.end())
    throw InputError("slicer: give at least one volume, and no null one");
  // Volumes on the same voxel grid share one set of rest indices and one map per section, so a
  // label volume on the CT's grid costs one more sample per pixel and nothing else.
  for (const Volume* v : m_volumes) {
    const VolumeGeometry& g = v->geometry();
    const Mat3 index_from_world = g.index_from_world_linear();
    auto same = std::find_if(m_grids.begin(), m_grids.end(), [&](const VoxelGrid& f) {
      return f.origin == g.origin && f.index_from_world == index_from_world;
    });
    if (same == m_grids.end()) {
      VoxelGrid f{g.origin, index_from_world, {}};
      f.rest_index.reserve(mesh.num_nodes());
      for (const Vec3& x : mesh.rest_nodes()) f.rest_index.push_back(index_from_world * (x - g.origin));
      m_grids.push_back(std::move(f));
      same = m_grids.end() - 1;
    }
    m_grid_of_volume.push_back(static_cast<int>(same - m_grids.begin()));
  }
  const auto boundary_nodes = mesh.boundary_nodes();
  m_boundary_distance.resize(boundary_nodes.size());
  for (const BoundaryFace& bf : mesh.boundary_faces()) {
    std::array<std::int32_t, 4> corners = mesh.face_corners(bf.element, bf.face);
    for (std::int32_t& n : corners)
      if (n >= 0)
        n = static_cast<std::int32_t>(std::lower_bound(boundary_nodes.begin(), boundary_nodes.end(), n) -
                                      boundary_nodes.begin());
    m_boundary_face_corners.push_back(corners);
  }
}

const Slicer::NodeOnPlane& Slicer::node(std::int32_t n) {
  NodeOnPlane& cached = m_node_on_plane[n];
  if (m_node_visit[n] == m_visit) return cached;
  m_node_visit[n] = m_visit;
  const Vec3& x = m_deformed[n];
  if (!x.allFinite()) {
    if (m_bad_node < 0) m_bad_node = n;
    cached = {std::numeric_limits<double>::quiet_NaN(), Vec2::Zero()};
    return cached;
  }
  const Vec3 r = x - m_plane.origin;
  cached.distance = r.dot(m_normal);
  cached.pixel = {r.dot(m_u_per_pixel), r.dot(m_v_per_pixel)};
  return cached;
}

std::span<const std::int32_t> Slicer::corners(std::int32_t element) const {
  // Every type lists its corners first (VTK order).
  const auto e = static_cast<std::size_t>(element);
  return m_mesh.element_nodes(e).first(static_cast<std::size_t>(m_mesh.corners_per_element(e)));
}

bool Slicer::touches_plane(std::int32_t element) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (std::int32_t n : corners(element)) {
    const double d = node(n).distance;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return lo <= 0.0 && hi >= 0.0;
}

template <class Element>
void Slicer::build_cross_section(std::size_t slot) {
  const std::int32_t element = m_walked[slot];
  const std::span<const std::int32_t> tet = corners(element);
  // The walk has projected every corner of the element: read the cache only.
  const auto node = [this](std::int32_t n) -> const NodeOnPlane& {
    WS_DCHECK(m_node_visit[n] == m_visit);  // the walk projects every corner of a walked element
    return m_node_on_plane[n];
  };
  unsigned above = 0;
  for (int k = 0; k < Element::kNumCorners; ++k)
    if (node(tet[k]).distance >= 0.0) above |= 1u << k;

  CrossSection& s = m_sections[slot];  // every field but these two is set once a vertex is found
  s.element = element;
  s.num_vertices = 0;
  // Each vertex as the pair of nodes it interpolates and the weight of the second, so that every
  // voxel grid's rest index is interpolated with the same numbers.
  std::array<std::int32_t, CrossSection::kMaxVertices> from{}, to{};
  std::array<double, CrossSection::kMaxVertices> weight{};
  // The same vertices in the element's reference coordinates (its corners' xi, interpolated;
  // a 10-node tet's corners are its corner tet's).
  std::array<Vec3, CrossSection::kMaxVertices> reference;
  const auto corner_xi = [](int k) -> Vec3 {
    return Vec3(Element::kCorners[k][0], Element::kCorners[k][1], Element::kCorners[k][2]);
  };
  const auto& cycle = CrossSectionMarker<Element>::cycle(above);
  if (cycle.size > 0) {
    for (int c = 0; c < cycle.size; ++c) {
      const auto& ends = Element::kEdges[cycle.edges[c]];
      // Canonical direction (lower node id first) makes shared edges bit-identical; a node
      // exactly on the plane is the vertex itself.
      const bool first_lower = tet[ends[0]] < tet[ends[1]];
      const std::int32_t a = first_lower ? tet[ends[0]] : tet[ends[1]];
      const std::int32_t b = first_lower ? tet[ends[1]] : tet[ends[0]];
      const Vec3 xi_a = corner_xi(first_lower ? ends[0] : ends[1]), xi_b = corner_xi(first_lower ? ends[1] : ends[0]);
      const NodeOnPlane& na = node(a);
      const NodeOnPlane& nb = node(b);
      if (na.distance == 0.0) {
        s.vertices[c] = na.pixel, from[c] = to[c] = a, reference[c] = xi_a;
      } else if (nb.distance == 0.0) {
        s.vertices[c] = nb.pixel, from[c] = to[c] = b, reference[c] = xi_b;
      } else {
        const double t = na.distance / (na.distance - nb.distance);
        s.vertices[c] = na.pixel + t * (nb.pixel - na.pixel);
        from[c] = a, to[c] = b, weight[c] = t;
        reference[c] = xi_a + t * (xi_b - xi_a);
      }
    }
    s.num_vertices = cycle.size;
  } else {
    // Touching from above only: the element images the plane where one of its boundary faces
    // lies in it (no element below would otherwise cover that face).
    for (int f = 0; f < Element::kNumFaces && s.num_vertices == 0; ++f) {
      if (m_mesh.face_neighbor(element, f) >= 0) continue;
      const auto& face = Element::kFaces[f];
      bool in_plane = true;
      const int size = Element::kFaceSizes[f];
      for (int c = 0; c < size; ++c) in_plane = in_plane && node(tet[face[c]]).distance == 0.0;
      if (!in_plane) continue;
      for (int c = 0; c < size; ++c) {
        s.vertices[c] = node(tet[face[c]]).pixel;
        from[c] = to[c] = tet[face[c]];
        reference[c] = corner_xi(face[c]);
      }
      s.num_vertices = size;
    }
    if (s.num_vertices == 0) return;  // an empty slot, dropped by compact_cross_sections
  }
  const FitVertices fit = fit_vertices(s);
  const std::size_t further_grids = m_grids.size() - 1;
  for (std::size_t f = 0; f < m_grids.size(); ++f) {
    const std::vector<Vec3>& rest = m_grids[f].rest_index;
    std::array<Vec3, CrossSection::kMaxVertices> index;
    for (int c = 0; c < s.num_vertices; ++c)
      index[c] = from[c] == to[c] ? rest[from[c]] : Vec3(rest[from[c]] + weight[c] * (rest[to[c]] - rest[from[c]]));
    const IndexMap map = fit_index_map(s, fit, index);
    if (f == 0)
      s.index_at_origin = map.at_origin, s.index_per_i = map.per_i, s.index_per_j = map.per_j;
    else
      m_further_maps[slot * further_grids + f - 1] = map;
  }
  if (m_pixel_mapping != PixelMapping::Affine) m_reference_maps[slot] = fit_index_map(s, fit, reference);
  build_edges(s);

  std::uint8_t flags = 0;
  if constexpr (Element::kPixelMapping == PixelMapping::PerPixel) {
    ElementNodes<Element> x;
    for (int k = 0; k < Element::kNumNodes; ++k) x[k] = m_deformed[tet[k]];
    if (!jacobian_is_positive<Element>(x)) flags |= kInvertedSlot | kHullSearchSlot;
    // The corner section holds the cell's pixels where the plane cuts its edges as it would a
    // convex cell's (one cycle through every cut edge) and no curved boundary face (a
    // quadrilateral) crosses the plane: across an interior face, a neighbour's corner section
    // holds the pixels between the face and its chord. Otherwise the cell's hull is searched too.
    int cut_edges = 0;
    for (const auto& e : Element::kEdges) cut_edges += ((above >> e[0]) & 1u) != ((above >> e[1]) & 1u);
    if (cycle.size > 0 && cut_edges != cycle.size) flags |= kHullSearchSlot;
    for (int f = 0; f < Element::kNumFaces && (flags & kHullSearchSlot) == 0; ++f) {
      if (Element::kFaceSizes[f] != 4 || m_mesh.face_neighbor(element, f) >= 0) continue;  // triangles are flat
      const auto& face = Element::kFaces[f];
      double lo = node(tet[face[0]]).distance, hi = lo;
      for (int c = 1; c < 4; ++c)
        lo = std::min(lo, node(tet[face[c]]).distance), hi = std::max(hi, node(tet[face[c]]).distance);
      if (!(lo < 0.0 && hi > 0.0)) continue;
      // Planar within a billionth of its size: no pixel centre lies between the face and its chord.
      const Vec3 a = x[face[0]], b = x[face[1]], c = x[face[2]], d = x[face[3]];
      const Vec3 normal = (c - a).cross(d - b);
      const double size = std::max((c - a).norm(), (d - b).norm());
      if (std::abs((b - a).dot(normal)) > 1e-9 * size * normal.norm()) flags |= kHullSearchSlot;
    }
  } else if (!(Tet4::six_signed_volume(m_deformed[tet[0]], m_deformed[tet[1]], m_deformed[tet[2]], m_deformed[tet[3]]) >
               0.0)) {
    flags |= kInvertedSlot;
  }
  m_slot_flags[slot] = flags;
}

template <class Element>
void Slicer::build_hull_section(std::int32_t section, bool folded) {
  const std::span<const std::int32_t> nodes = corners(m_sections[static_cast<std::size_t>(section)].element);
  HullSection& h = m_hulls.emplace_back();
  h.section = section, h.folded = folded;
  // The hull's edges are among the segments between its corners, so its cut is the convex hull of
  // where the plane crosses the segments from each corner on or above it to each one below.
  std::array<Vec2, HullSection::kMaxVertices> points;
  int count = 0;
  for (int a = 0; a < Element::kNumCorners; ++a) {
    const NodeOnPlane& na = m_node_on_plane[nodes[a]];
    if (!(na.distance >= 0.0)) continue;
    for (int b = 0; b < Element::kNumCorners; ++b) {
      const NodeOnPlane& nb = m_node_on_plane[nodes[b]];
      if (!(nb.distance < 0.0)) continue;
      WS_DCHECK(count < HullSection::kMaxVertices);  // at most 4 corners above times 4 below
      const double t = na.distance / (na.distance - nb.distance);
      points[count++] = na.pixel + t * (nb.pixel - na.pixel);
    }
  }
  convex_hull(points, count, h);
  if (h.num_vertices < 3) {  // no area: the corner section has every pixel
    m_hulls.pop_back();
    return;
  }
  build_edges(h);
  ++m_stats.hull_searched_elements;
}

void Slicer::compact_cross_sections() {
  const std::size_t further_grids = m_grids.size() - 1;
  const bool reference = m_pixel_mapping != PixelMapping::Affine;
  std::size_t kept = 0;
  for (std::size_t slot = 0; slot < m_walked.size(); ++slot) {
    if (m_sections[slot].num_vertices == 0) continue;
    if (kept != slot) {
      m_sections[kept] = m_sections[slot];
      std::copy_n(m_further_maps.begin() + static_cast<std::ptrdiff_t>(slot * further_grids), further_grids,
                  m_further_maps.begin() + static_cast<std::ptrdiff_t>(kept * further_grids));
      if (reference) m_reference_maps[kept] = m_reference_maps[slot];
    }
    const std::uint8_t flags = m_slot_flags[slot];
    if ((flags & kInvertedSlot) != 0) {
      if (m_stats.first_inverted.size() < 16) m_stats.first_inverted.push_back(m_sections[kept].element);
      ++m_stats.inverted_elements;
    }
    if ((flags & kHullSearchSlot) != 0)
      visit_element(m_mesh.element_type(static_cast<std::size_t>(m_sections[kept].element)), [&](auto element) {
        using Element = decltype(element);
        if constexpr (Element::kPixelMapping == PixelMapping::PerPixel)
          build_hull_section<Element>(static_cast<std::int32_t>(kept), (flags & kInvertedSlot) != 0);
      });
    ++kept;
  }
  m_sections.resize(kept);
  m_further_maps.resize(kept * further_grids);
  if (reference) m_reference_maps.resize(kept);
}

void Slicer::cut(const ImagePlane& plane, std::span<const Vec3> deformed_nodes, int threads) {
  plane.validate("image plane");
  if (deformed_nodes.size() != m_mesh.num_nodes())
    throw InputError(fmt::format("deformed nodes: expected {} positions (one per mesh node) but got {}",
                                 m_mesh.num_nodes(), deformed_nodes.size()));
  m_plane = plane;
  m_normal = plane.normal();
  m_u_per_pixel = plane.u / plane.spacing[0];
  m_v_per_pixel = plane.v / plane.spacing[1];
  m_deformed = deformed_nodes;
  if (++m_visit == 0) {  // the visit stamp wrapped: forget every stamp once in 2^32 slices
    std::fill(m_node_visit.begin(), m_node_visit.end(), 0);
    std::fill(m_element_visit.begin(), m_element_visit.end(), 0);
    m_visit = 1;
  }
  m_walked.clear();
  m_hulls.clear();
  reset_keeping_capacity(m_stats);
  m_bad_node = -1;

  // Every connected piece of the section has part of its outline on the mesh boundary, so the
  // boundary faces that touch the plane seed every piece; face neighbours that touch the plane
  // reach the rest (through nodes and edges on the plane too, since those touch as well).
  // The seed scan is the one per-frame cost that grows with the mesh (its boundary, not its
  // volume): distances only, in two dense passes. A non-finite boundary node is an error here:
  // it fails both comparisons below, so with every boundary node bad no element would be visited
  // and the frame would come out empty instead of refused. Interior nodes are checked by node()
  // when an element that uses them is visited.
  m_stack.clear();
  const auto boundary_nodes = m_mesh.boundary_nodes();
  for (std::size_t k = 0; k < boundary_nodes.size(); ++k) {
    const double d = (m_deformed[boundary_nodes[k]] - plane.origin).dot(m_normal);
    m_boundary_distance[k] = d;
    if (!std::isfinite(d) && m_bad_node < 0) m_bad_node = boundary_nodes[k];
  }
  const auto boundary_faces = m_mesh.boundary_faces();
  for (std::size_t f = 0; f < boundary_faces.size(); ++f) {
    const auto& c = m_boundary_face_corners[f];
    const double d0 = m_boundary_distance[c[0]], d1 = m_boundary_distance[c[1]], d2 = m_boundary_distance[c[2]];
    const double d3 = c[3] >= 0 ? m_boundary_distance[c[3]] : d2;
    if (!(std::min({d0, d1, d2, d3}) <= 0.0 && std::max({d0, d1, d2, d3}) >= 0.0)) continue;
    const std::int32_t e = boundary_faces[f].element;
    if (m_element_visit[e] == m_visit) continue;
    m_element_visit[e] = m_visit;
    touches_plane(e);  // projects its corners, which build_cross_section reads
    m_stack.push_back(e);
  }
  while (!m_stack.empty()) {
    const std::int32_t e = m_stack.back();
    m_stack.pop_back();
    m_walked.push_back(e);
    const int faces = m_mesh.faces_per_element(static_cast<std::size_t>(e));
    for (int f = 0; f < faces; ++f) {
      const std::int32_t next = m_mesh.face_neighbor(e, f);
      // Stamped whether or not it touches: a neighbour off the plane is tested once, not once
      // per cut element around it.
      if (next < 0 || m_element_visit[next] == m_visit) continue;
      m_element_visit[next] = m_visit;
      if (touches_plane(next)) m_stack.push_back(next);
    }
  }
  if (m_bad_node >= 0) {
    const Vec3& x = m_deformed[m_bad_node];
    throw InputError(fmt::format("deformed node {} is not finite ({}, {}, {}): check the displacement field",
                                 m_bad_node, x.x(), x.y(), x.z()));
  }
  m_stats.visited_elements = static_cast<std::int64_t>(m_walked.size());
  // Each slot is written by one chunk only; the compaction then keeps the walk's order, so the
  // sections (and every image) are the same for any thread count.
  m_sections.resize(m_walked.size());
  m_further_maps.resize(m_walked.size() * (m_grids.size() - 1));
  m_reference_maps.resize(m_pixel_mapping != PixelMapping::Affine ? m_walked.size() : 0);
  m_slot_flags.resize(m_walked.size());
  // Elements are cut by their corners (CornerElement); a mixed mesh chooses per element.
  if (m_mesh.is_mixed()) {
    parallel_for(
        static_cast<std::int64_t>(m_walked.size()), threads, kCutChunk, [&](std::int64_t begin, std::int64_t end) {
          for (std::int64_t k = begin; k < end; ++k) {
            const auto slot = static_cast<std::size_t>(k);
            visit_element(m_mesh.element_type(static_cast<std::size_t>(m_walked[slot])),
                          [&](auto element) { build_cross_section<typename decltype(element)::CornerElement>(slot); });
          }
        });
  } else {
    visit_element(m_mesh.element_type(), [&](auto element) {
      using Corner = typename decltype(element)::CornerElement;
      parallel_for(static_cast<std::int64_t>(m_walked.size()), threads, kCutChunk,
                   [&](std::int64_t begin, std::int64_t end) {
                     for (std::int64_t k = begin; k < end; ++k)
                       build_cross_section<Corner>(static_cast<std::size_t>(k));
                   });
    });
  }
  compact_cross_sections();
  m_stats.cut_elements = static_cast<std::int64_t>(m_sections.size());
  bin_rows();
}

void Slicer::bin_rows() {
  const std::int64_t height = m_plane.size[1];
  const std::int64_t width = m_plane.size[0];
  m_stats.section_rows =
      bin_polygon_rows<CrossSection>(m_sections, width, height, m_row_start, m_row_sections, m_row_cursor);
  if (m_hulls.empty()) {
    m_hull_row_start.clear();
    return;
  }
  bin_polygon_rows<HullSection>(m_hulls, width, height, m_hull_row_start, m_hull_row_items, m_row_cursor);
}

template <class Visit>
void Slicer::for_each_span_in_row(std::int64_t row, Visit&& visit, double x_begin, double x_end) const {
  for_each_polygon_span<CrossSection>(m_sections, m_row_start, m_row_sections, row, m_plane.size[0], visit, x_begin,
                                      x_end);
}

std::vector<PixelSpan> Slicer::pixel_spans() const {
  std::vector<PixelSpan> spans;
  for (std::int64_t row = 0; row < m_plane.size[1]; ++row)
    for_each_span_in_row(row, [&](std::int32_t section, std::int64_t begin, std::int64_t end) {
      spans.push_back(
          {static_cast<std::int32_t>(row), static_cast<std::int32_t>(begin), static_cast<std::int32_t>(end), section});
    });
  return spans;
}

namespace {

// The per-pixel loop: rest index by three multiply-adds, then the sampler. The sampler and the
// map are taken by value so that they live in registers, not behind the output's pointer.
template <class Sampler>
[[gnu::always_inline]] inline void fill_span(const Sampler sampler, const Vec3 at_row, const Vec3 per_pixel,
                                             std::int64_t begin, std::int64_t end, float* out) {
  detail::sample_span(sampler, at_row.x(), at_row.y(), at_row.z(), per_pixel.x(), per_pixel.y(), per_pixel.z(), begin,
                      end, out);
}

// A span's rest indices, formed as fill_span forms them (so the image is bit for bit the same),
// into separate x, y and z rows.
void write_span_indices(bool avx2, const Vec3& at_row, const Vec3& per_pixel, std::int64_t begin, std::int64_t end,
                        double* __restrict x, double* __restrict y, double* __restrict z) {
  detail::line_points(avx2, {at_row.x(), at_row.y(), at_row.z(), per_pixel.x(), per_pixel.y(), per_pixel.z()}, begin,
                      end, x, y, z);
}

void prepare_image(const ImagePlane& plane, const SliceOptions& options, std::size_t num_volumes, SliceImage& image) {
  const auto n = static_cast<std::size_t>(plane.num_pixels());
  image.plane = plane;
  image.intensity.resize(n);
  image.further_intensities.resize(num_volumes - 1);
  for (auto& further : image.further_intensities) further.resize(n);
  image.element_ids.resize(options.element_ids ? n : 0);
  image.rest_points.resize(options.rest_points ? 3 * n : 0);
}

// Marks pixels [begin, end) of a row as imaged by no element, with `value` and element id `id`.
void clear_pixels(const SliceOptions& options, std::int64_t width, std::int64_t row, std::int64_t begin,
                  std::int64_t end, float value, std::int32_t id, SliceImage& image) {
  const auto first = static_cast<std::size_t>(row * width + begin);
  const auto count = static_cast<std::size_t>(end - begin);
  std::fill_n(image.intensity.begin() + first, count, value);
  for (auto& further : image.further_intensities) std::fill_n(further.begin() + first, count, value);
  if (options.element_ids) std::fill_n(image.element_ids.begin() + first, count, id);
  if (options.rest_points)
    std::fill_n(image.rest_points.begin() + 3 * first, 3 * count, std::numeric_limits<double>::quiet_NaN());
}

// Resets one row to "outside the mesh" inside the field of view and "outside the field" beyond it.
void clear_row(const SliceOptions& options, std::int64_t width, std::int64_t row, SliceImage& image) {
  if (options.field_of_view == nullptr) {
    clear_pixels(options, width, row, 0, width, options.background, kOutsideMesh, image);
    return;
  }
  clear_pixels(options, width, row, 0, width, options.outside_field_value, kOutsideFieldOfView, image);
  for (const PixelMask::Span& s : options.field_of_view->row(row))
    clear_pixels(options, width, row, s.begin, s.end, options.background, kOutsideMesh, image);
}

// Calls visit(begin, end) for the parts of [begin, end) inside the row's field of view.
template <class Visit>
void within_field(const SliceOptions& options, std::int64_t row, std::int64_t begin, std::int64_t end, Visit&& visit) {
  if (options.field_of_view == nullptr) {
    visit(begin, end);
    return;
  }
  for (const PixelMask::Span& s : options.field_of_view->row(row)) {
    const std::int64_t b = std::max<std::int64_t>(begin, s.begin), e = std::min<std::int64_t>(end, s.end);
    if (b < e) visit(b, e);
  }
}

void check_field_of_view(const ImagePlane& plane, const SliceOptions& options) {
  const PixelMask* mask = options.field_of_view;
  if (mask != nullptr && (mask->width() != plane.size[0] || mask->height() != plane.size[1]))
    throw InputError(fmt::format("field of view: a {} x {} pixel mask does not fit a {} x {} pixel image",
                                 mask->width(), mask->height(), plane.size[0], plane.size[1]));
}

}  // namespace

template <class Element, class Sampler>
void Slicer::fill_curved_span(const Sampler& sampler, const CrossSection& s, SpanSource source, std::int64_t row,
                              std::int64_t begin, std::int64_t end, const SliceOptions& options, SliceImage& image,
                              SliceStats& stats, Vec3* rest_positions, std::uint8_t* claims) const {
  const std::int64_t width = m_plane.size[0];
  WS_DCHECK(0 <= begin && begin <= end && end <= width && 0 <= row && row < m_plane.size[1]);
  WS_DCHECK(&s >= m_sections.data() && &s < m_sections.data() + m_sections.size());
  const VoxelGrid& grid = m_grids[0];
  const bool mixed = m_mesh.is_mixed();
  // The maps of the section's element and of the last neighbour a pixel crossed into, so that
  // a pixel beyond a face does not make the next one rebuild the section's element.
  struct Loaded {
    std::int32_t element = -1;
    PolynomialMap<Element> deformed_map, rest_map;
    double size = 0.0;        // the deformed element's extent, the scale of inverse_map's tolerances
    double rest_scale = 0.0;  // sum_d max|dX/dxi_d|: turns reference error into rest-frame mm
    InverseNormHint hint;     // the last ||J^-1|| formed in it, and where
  };
  std::array<Loaded, 2> slots;
  const auto load = [&](std::int32_t e) -> Loaded& {
    Loaded& slot = slots[e == s.element ? 0 : 1];
    if (slot.element == e) return slot;
    const auto nodes = m_mesh.element_nodes(static_cast<std::size_t>(e));
    ElementNodes<Element> deformed, rest;
    for (int k = 0; k < Element::kNumNodes; ++k)
      deformed[k] = m_deformed[nodes[k]], rest[k] = m_mesh.rest_nodes()[nodes[k]];
    slot.deformed_map = PolynomialMap<Element>(deformed);
    slot.size = element_detail::element_size<Element>(deformed);
    slot.rest_map = PolynomialMap<Element>(rest);
    slot.rest_scale = slot.rest_map.derivative_bounds().sum();
    slot.hint = {};
    slot.element = e;
    return slot;
  };
  // Each pixel's Newton starts from an extrapolation of the span's anchors: the last pixels (up
  // to three, newest first) that Newton solved in the section's element. In a smooth map their
  // quadratic extrapolation is within micrometres of the answer, so Newton mostly needs one step
  // at 1e-9 mm and none at a loose tolerance. Pixels certified without a step are no anchors
  // (but the first of a span is): an extrapolation through answers off by up to the tolerance
  // would magnify their error, where a Newton step leaves one far inside it.
  // Without anchors a pixel starts from the corner section's affine map to reference
  // coordinates (off by the element's curvature); with one, from it moved by that map's step.
  const IndexMap& reference = m_reference_maps[static_cast<std::size_t>(&s - m_sections.data())];
  const Vec3 reference_at_row = reference.at_origin + static_cast<double>(row) * reference.per_j;
  std::array<double, 3> anchor_at{};
  std::array<Vec3, 3> anchor_xi;
  int anchors = 0;
  const auto predicted = [&](double at) -> Vec3 {
    if (anchors == 0) return reference_at_row + at * reference.per_i;
    if (anchors == 1) return anchor_xi[0] + (at - anchor_at[0]) * reference.per_i;
    const double x0 = anchor_at[0], x1 = anchor_at[1];
    if (anchors == 2) return anchor_xi[0] + ((at - x0) / (x0 - x1)) * (anchor_xi[0] - anchor_xi[1]);
    const double x2 = anchor_at[2];  // Lagrange through three anchors, not necessarily adjacent
    return ((at - x1) * (at - x2) / ((x0 - x1) * (x0 - x2))) * anchor_xi[0] +
           ((at - x0) * (at - x2) / ((x1 - x0) * (x1 - x2))) * anchor_xi[1] +
           ((at - x0) * (at - x1) / ((x2 - x0) * (x2 - x1))) * anchor_xi[2];
  };
  for (std::int64_t i = begin; i < end; ++i) {
    // An element already holds it: a hull reaches beyond its cell, and corner sections of cells
    // cut in patterns no convex cell has may overlap.
    if (claims[i] == kClaimedPixel) continue;
    const std::int64_t pixel = row * width + i;
    const Vec3 p = m_plane.pixel_centre(static_cast<double>(i), static_cast<double>(row));
    // Newton in the section's element, warm-started from the pixels before and stopped once
    // the rest-frame error is certified below the map tolerance; a pixel whose coordinates
    // leave the element crosses that face, since the corner section only approximates the
    // curved element near its faces. What the certified Newton cannot settle inside the element
    // goes to inverse_map, with its fallbacks.
    std::int32_t element = s.element;
    Vec3 start = predicted(static_cast<double>(i));
    int iterations = 0;
    bool found = false, outside = false;
    bool excluded = false;  // the whole-cell search proved that the cell does not hold it
    Vec3 xi = start;
    Vec3 x_rest;
    for (int hop = 0; hop <= kMaxHops && !found && !outside; ++hop) {
      if (mixed && m_mesh.element_type(static_cast<std::size_t>(element)) != Element::kType) {
        // Across a face into another type (a mixed mesh): searched without the cached maps.
        const ElementStep step = visit_element(m_mesh.element_type(static_cast<std::size_t>(element)), [&](auto other) {
          return step_in_element<decltype(other)>(m_mesh, m_deformed, element, p, options.map_tolerance_mm,
                                                  kInsideTolerance);
        });
        iterations += step.iterations;
        if (step.found) {
          found = true, x_rest = step.rest;
          break;
        }
        if (!step.converged) break;
        if (step.next < 0)
          outside = true;
        else
          element = step.next, start = Element::centroid();
        continue;
      }
      Loaded& in = load(element);
      const CertifiedInverseResult c =
          certified_inverse_map<Element>(in.deformed_map, in.rest_scale, p, start, options.map_tolerance_mm, in.hint);
      iterations += c.iterations;
      Vec3 answer = c.xi;
      if (!c.certified || Element::exit_face(c.xi, kInsideTolerance) >= 0) {
        in.hint = {};  // formed outside the element, perhaps far outside
        const InverseMapResult r = inverse_map<Element>(in.deformed_map, in.size, p, start);
        iterations += r.iterations;
        if (!r.converged) break;
        answer = r.xi;
      }
      const int face = Element::exit_face(answer, kInsideTolerance);
      if (face < 0) {
        found = true, xi = answer, x_rest = in.rest_map.point(xi);
        break;
      }
      const std::int32_t next = m_mesh.face_neighbor(element, face);
      if (next < 0)
        outside = true;
      else
        element = next, start = Element::centroid();
    }
    if (!found && (source == SpanSource::FoldedHull || source == SpanSource::LastResort)) {
      // A folded cell can hold the pixel although Newton left it: search the cell itself (the
      // bracketing search keeps every part of the cube whose image may hold the pixel).
      Loaded& in = load(s.element);
      InverseMapOptions whole_cell;
      whole_cell.bracket_margin = 0.0;
      const InverseMapResult r = inverse_map<Element>(in.deformed_map, in.size, p, Element::centroid(), whole_cell);
      iterations += r.iterations;
      if (r.converged && Element::exit_face(r.xi, kInsideTolerance) < 0)
        found = true, outside = false, element = s.element, xi = r.xi, x_rest = in.rest_map.point(xi);
      else  // an affine map's one preimage, outside, proves that the cell does not hold it
        excluded = r.excluded || (Element::kAffine && r.converged);
    }
    stats.newton_iterations += iterations;
    stats.max_newton_iterations = std::max(stats.max_newton_iterations, iterations);
    if (found && element == s.element) {
      if (iterations > 0 || anchors == 0) {
        for (int k = 2; k > 0; --k) anchor_at[k] = anchor_at[k - 1], anchor_xi[k] = anchor_xi[k - 1];
        anchor_at[0] = static_cast<double>(i), anchor_xi[0] = xi;
        anchors = std::min(anchors + 1, 3);
      }
    } else {
      anchors = 0;
    }
    if (found) {
      claims[i] = kClaimedPixel;
      if (source != SpanSource::CornerSection)
        ++stats.hull_pixels;
      else if (element != s.element)
        ++stats.reassigned_pixels;
      rest_positions[i] = x_rest;
      const Vec3 q = grid.index_from_world * (x_rest - grid.origin);
      image.intensity[pixel] = sampler(q.x(), q.y(), q.z());
      ++stats.pixels_inside;
      if (options.element_ids) image.element_ids[pixel] = element;
      if (options.rest_points) Eigen::Map<Vec3>(image.rest_points.data() + 3 * pixel) = x_rest;
    } else if (source == SpanSource::LastResort) {
      claims[i] = excluded ? kFreePixel : kUnresolvedClaim;  // locate_unresolved_pixel weighs the cells
    } else if (outside) {
      if (source == SpanSource::CornerSection) ++stats.reassigned_pixels;  // beyond the curved boundary face
    } else {
      claims[i] = kUnresolvedClaim;  // flagged at the row's end unless a later span claims it
    }
  }
}

template <class Sampler>
void Slicer::locate_unresolved_pixel(const Sampler& sampler, std::int64_t row, std::int64_t i,
                                     const SliceOptions& options, SliceImage& image, SliceStats& stats,
                                     Vec3* rest_positions, std::uint8_t* claims) const {
  const auto x = static_cast<double>(i), y = static_cast<double>(row);
  // A cell holds the pixel only if the projection of its corners' hull, which the bounding box
  // of its corners' projections holds, does (widened past the rounding of the projections).
  // Unresolved pixels are rare, so every cut cell is looked at.
  constexpr double kSlack = 1e-7;  // pixels
  bool every_cell_excluded = true;
  for (const CrossSection& s : m_sections) {
    Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const std::int32_t n : corners(s.element))
      lo = lo.cwiseMin(m_node_on_plane[n].pixel), hi = hi.cwiseMax(m_node_on_plane[n].pixel);
    if (x < lo.x() - kSlack || x > hi.x() + kSlack || y < lo.y() - kSlack || y > hi.y() + kSlack) continue;
    claims[i] = kFreePixel;
    visit_element(m_mesh.element_type(static_cast<std::size_t>(s.element)), [&](auto element) {
      fill_curved_span<decltype(element)>(sampler, s, SpanSource::LastResort, row, i, i + 1, options, image, stats,
                                          rest_positions, claims);
    });
    if (claims[i] == kClaimedPixel) return;
    every_cell_excluded = every_cell_excluded && claims[i] == kFreePixel;
  }
  // No cell holds it: outside the mesh, as cleared. Otherwise a search gave up: flagged.
  claims[i] = every_cell_excluded ? kFreePixel : kUnresolvedClaim;
}

// One sample of a fused slab: how its values combine into the output layers.
struct Slicer::SlabPass {
  SlabMode mode;
  double weight;  // mean: the sample's weight; max/min: > 0 if the sample takes part
  bool central;   // writes the element ids and rest positions
  double* sums;   // mean: running weighted sums, layer-major (layers x pixels)
  std::uint16_t* covered;
};

SliceStats Slicer::slice(const ImagePlane& plane, std::span<const Vec3> deformed_nodes, const SliceOptions& options,
                         SliceImage& image) {
  plane.validate("image plane");
  check_field_of_view(plane, options);
  options.validate();
  if (options.slab.samples == 1)
    slice_plane(plane, deformed_nodes, options, image);
  else if (maps_per_pixel(options))
    reduce_slab(plane, deformed_nodes, options, image);
  else
    fuse_slab(plane, deformed_nodes, options, image);
  return m_stats;
}

std::vector<SliceStats> Slicer::slice_planes(std::span<const ImagePlane> planes, std::span<const Vec3> deformed_nodes,
                                             const SliceOptions& options, std::span<SliceImage> images,
                                             std::span<const PixelMask* const> fields_of_view) {
  if (images.size() != planes.size())
    throw InputError(fmt::format("slice_planes: {} images for {} planes", images.size(), planes.size()));
  if (!fields_of_view.empty() && fields_of_view.size() != planes.size())
    throw InputError(
        fmt::format("slice_planes: {} fields of view for {} planes", fields_of_view.size(), planes.size()));
  std::vector<SliceStats> stats;
  SliceOptions o = options;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    if (!fields_of_view.empty()) o.field_of_view = fields_of_view[k];
    stats.push_back(slice(planes[k], deformed_nodes, o, images[k]));
  }
  return stats;
}

bool Slicer::maps_per_pixel(const SliceOptions& options) const {
  return m_pixel_mapping == PixelMapping::PerPixel ||
         (m_pixel_mapping == PixelMapping::AffineOrPerPixel && options.quadratic_undeforming);
}

void Slicer::split_rows_into_bands(int bands, const SliceOptions& options) {
  const std::int64_t height = m_plane.size[1];
  const auto width = static_cast<double>(m_plane.size[0]);
  const std::int64_t chunks = (height + kRowChunk - 1) / kRowChunk;
  bands = static_cast<int>(std::clamp<std::int64_t>(bands, 1, chunks));
  if (bands == 1) {  // one thread: no split to estimate, every frame
    m_row_bands = {0, height};
    return;
  }
  // A row's work: its pixels in the field of view and a fixed cost per span (measured as about a
  // dozen pixels' sampling); a row no section crosses is only cleared.
  constexpr double kSpanCost = 12.0;
  const auto row_work = [&](std::int64_t row) {
    const std::int64_t spans = m_row_start[row + 1] - m_row_start[row];
    if (spans == 0) return 1.0 + width / 16.0;
    double pixels = width;
    if (options.field_of_view != nullptr) {
      pixels = 0.0;
      for (const PixelMask::Span& s : options.field_of_view->row(row)) pixels += static_cast<double>(s.end - s.begin);
    }
    return pixels + kSpanCost * static_cast<double>(spans);
  };
  double total = 0.0;
  for (std::int64_t row = 0; row < height; ++row) total += row_work(row);
  m_row_bands.assign(static_cast<std::size_t>(bands) + 1, height);
  m_row_bands[0] = 0;
  double done = 0.0;
  int band = 1;
  for (std::int64_t row = 0; row < height && band < bands; ++row) {
    done += row_work(row);
    const std::int64_t next = row + 1;
    if (next % kRowChunk == 0 && done >= total * band / bands) m_row_bands[band++] = next;
  }
}

void Slicer::slice_plane(const ImagePlane& plane, std::span<const Vec3> deformed_nodes, const SliceOptions& options,
                         SliceImage& image, const SlabPass* pass) {
  cut(plane, deformed_nodes, options.threads);
  if (pass == nullptr) prepare_image(plane, options, m_volumes.size(), image);
  const bool write_ids = pass == nullptr || pass->central;
  const std::int64_t width = plane.size[0];
  const std::int64_t height = plane.size[1];
  const Mat3 world_from_index = m_volumes[0]->geometry().world_from_index_linear();
  const Vec3 volume_origin = m_volumes[0]->geometry().origin;
  const bool per_pixel = maps_per_pixel(options);
  // Hexahedra, wedges or pyramids: pixels no section's element could map back are searched for
  // in every cut cell around them (a 10-node tet's are flagged at once).
  const bool has_per_pixel_cells = m_pixel_mapping == PixelMapping::PerPixel;
  const std::size_t further_grids = m_grids.size() - 1;
  // Counts per chunk of rows, merged in row order: the statistics do not depend on the threads.
  // A member, reset and reused: a warm frame allocates nothing.
  std::vector<ChunkStats>& chunk_stats = m_chunk_stats;
  chunk_stats.resize(static_cast<std::size_t>((height + kRowChunk - 1) / kRowChunk));
  for (ChunkStats& c : chunk_stats) reset_keeping_capacity(c.stats);
  // Scratch rows per thread, not per chunk: a thread's rows stay in its core's cache. A loop
  // never runs more threads than it has chunks of rows, so a large thread count costs nothing.
  const std::int64_t workers =
      std::min<std::int64_t>(resolve_thread_count(options.threads), static_cast<std::int64_t>(chunk_stats.size()));
  const std::size_t scratch_size = static_cast<std::size_t>(workers) * static_cast<std::size_t>(width);
  if (per_pixel && m_rest_rows.size() < scratch_size) m_rest_rows.resize(scratch_size);
  if (per_pixel && m_claim_rows.size() < scratch_size) m_claim_rows.resize(scratch_size);
  if (pass != nullptr && m_scratch_rows.size() < scratch_size) m_scratch_rows.resize(scratch_size);
  // One volume through affine maps (the common case): a row's spans only write the rest index
  // of each pixel, and one kernel call then samples the whole row. Short spans (a dozen pixels
  // in a typical frame) would otherwise each pay the kernel's start and a ragged last block.
  const bool batch_rows = !per_pixel && pass == nullptr && m_volumes.size() == 1;
  const bool avx2 = detail::use_avx2();
  // A row of intensities and nothing else, sampled in one call: the call writes every pixel
  // between its spans' ends (a gap's NaN index samples the background), so only the pixels
  // beyond them are cleared, after the spans are known.
  const bool clear_after =
      batch_rows && options.field_of_view == nullptr && !options.element_ids && !options.rest_points;
  if (batch_rows && m_index_rows.size() < 3 * scratch_size) m_index_rows.resize(3 * scratch_size);

  // A slab pass samples each layer's span into a scratch row, then combines it into the output.
  const auto combine = [&](std::size_t layer, std::int64_t row, std::int64_t begin, std::int64_t end,
                           const float* values) {
    // Locals and restrict: the loops must not reload the weight or fear that the outputs alias.
    const std::int64_t first = row * width;
    const double weight = pass->weight;
    const float* __restrict in = values;
    if (pass->mode == SlabMode::Mean) {
      double* __restrict sum = pass->sums + layer * static_cast<std::size_t>(width * height) + first;
      for (std::int64_t i = begin; i < end; ++i) sum[i] += weight * in[i];
      return;
    }
    if (!(weight > 0.0)) return;
    float* __restrict out = (layer == 0 ? image.intensity : image.further_intensities[layer - 1]).data() + first;
    if (pass->mode == SlabMode::Max)
      for (std::int64_t i = begin; i < end; ++i) out[i] = std::max(out[i], in[i]);
    else
      for (std::int64_t i = begin; i < end; ++i) out[i] = std::min(out[i], in[i]);
  };
  // Volumes 1.. sample the same pixels through their own grid's map (or, per pixel, the same
  // rest position), dispatched once per span.
  const auto fill_further = [&](std::size_t section, std::int64_t row, std::int64_t begin, std::int64_t end,
                                const Vec3* rest_positions, float* scratch) {
    for (std::size_t v = 1; v < m_volumes.size(); ++v) {
      float* out = pass != nullptr ? scratch : image.further_intensities[v - 1].data() + row * width;
      const int f = m_grid_of_volume[v];
      with_sampler(*m_volumes[v], options.interpolation, options.background, [&](const auto sampler) {
        if (rest_positions != nullptr) {
          const VoxelGrid& grid = m_grids[f];
          for (std::int64_t i = begin; i < end; ++i) {
            if (std::isnan(rest_positions[i].x())) continue;  // left as cleared: outside or unresolved
            const Vec3 q = grid.index_from_world * (rest_positions[i] - grid.origin);
            out[i] = sampler(q.x(), q.y(), q.z());
          }
          return;
        }
        const CrossSection& s = m_sections[section];
        const IndexMap map = f == 0 ? IndexMap{s.index_at_origin, s.index_per_i, s.index_per_j}
                                    : m_further_maps[section * further_grids + static_cast<std::size_t>(f) - 1];
        fill_span(sampler, Vec3(map.at_origin + static_cast<double>(row) * map.per_j), map.per_i, begin, end, out);
      });
      if (pass != nullptr) combine(v, row, begin, end, scratch);
    }
  };

  with_sampler(*m_volumes[0], options.interpolation, options.background, [&](const auto sampler) {
    const auto fill_rows = [&](std::int64_t row_begin, std::int64_t row_end) {
      SliceStats& stats = chunk_stats[static_cast<std::size_t>(row_begin / kRowChunk)].stats;
      // One row of scratch per thread, in members sized before the loop: a warm frame
      // allocates nothing.
      const auto worker = static_cast<std::size_t>(worker_index());
      const std::span<Vec3> rest_positions =
          per_pixel ? std::span<Vec3>(m_rest_rows)
                          .subspan(worker * static_cast<std::size_t>(width), static_cast<std::size_t>(width))
                    : std::span<Vec3>();
      const std::span<float> scratch =
          pass != nullptr ? std::span<float>(m_scratch_rows)
                                .subspan(worker * static_cast<std::size_t>(width), static_cast<std::size_t>(width))
                          : std::span<float>();
      std::uint8_t* const claims = per_pixel ? m_claim_rows.data() + worker * static_cast<std::size_t>(width) : nullptr;
      double* const index_x = batch_rows ? m_index_rows.data() + 3 * worker * static_cast<std::size_t>(width) : nullptr;
      double* const index_y = batch_rows ? index_x + width : nullptr;
      double* const index_z = batch_rows ? index_y + width : nullptr;
      std::int64_t row_begin_used = 0, row_end_used = 0;  // the columns a row's spans covered
      for (std::int64_t row = row_begin; row < row_end; ++row) {
        if (pass == nullptr && !clear_after) clear_row(options, width, row, image);
        float* intensity = pass != nullptr ? scratch.data() : image.intensity.data() + row * width;
        const auto fill = [&](std::int32_t section, std::int64_t begin, std::int64_t end) {
          const CrossSection& s = m_sections[section];
          if (per_pixel) {
            visit_element(m_mesh.element_type(static_cast<std::size_t>(s.element)), [&](auto element) {
              fill_curved_span<decltype(element)>(sampler, s, SpanSource::CornerSection, row, begin, end, options,
                                                  image, stats, rest_positions.data(), claims);
            });
            return;
          }
          const Vec3 row_index = s.index_at_origin + static_cast<double>(row) * s.index_per_j;
          const Vec3 step = s.index_per_i;
          if (batch_rows) {
            write_span_indices(avx2, row_index, step, begin, end, index_x, index_y, index_z);
            row_begin_used = std::min(row_begin_used, begin), row_end_used = std::max(row_end_used, end);
          } else {
            fill_span(sampler, row_index, step, begin, end, intensity);
          }
          if (pass != nullptr) {
            combine(0, row, begin, end, intensity);
            std::uint16_t* __restrict covered = pass->covered + row * width;
            for (std::int64_t i = begin; i < end; ++i) ++covered[i];
          }
          if (m_volumes.size() > 1)
            fill_further(static_cast<std::size_t>(section), row, begin, end, nullptr, scratch.data());
          stats.pixels_inside += end - begin;
          if (!write_ids) return;
          if (options.element_ids) std::fill_n(image.element_ids.begin() + row * width + begin, end - begin, s.element);
          if (options.rest_points) {
            double* rest = image.rest_points.data() + 3 * (row * width);
            for (std::int64_t i = begin; i < end; ++i) {
              const Vec3 q = row_index + static_cast<double>(i) * step;
              Eigen::Map<Vec3>(rest + 3 * i) = volume_origin + world_from_index * q;
            }
          }
        };
        double field_begin = -1.0, field_end = std::numeric_limits<double>::infinity();
        if (options.field_of_view != nullptr) {
          const auto spans = options.field_of_view->row(row);
          if (spans.empty()) continue;
          field_begin = spans.front().begin, field_end = spans.back().end;
        }
        // Pixels no span covers keep a NaN index, which samples the background they were
        // cleared to; those outside the field of view are not sampled at all.
        // All bits set is a NaN, and memset stores it at full width.
        if (batch_rows) std::memset(index_x, 0xFF, static_cast<std::size_t>(width) * sizeof(double));
        if (per_pixel) {  // no pixel of the row claimed yet, and none with a rest position
          std::memset(claims, kFreePixel, static_cast<std::size_t>(width));
          std::fill(rest_positions.begin(), rest_positions.end(),
                    Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
        }
        row_begin_used = width, row_end_used = 0;
        for_each_span_in_row(
            row,
            [&](std::int32_t section, std::int64_t begin, std::int64_t end) {
              within_field(options, row, begin, end, [&](std::int64_t b, std::int64_t e) { fill(section, b, e); });
            },
            field_begin, field_end);
        if (per_pixel) {
          // Then the pixels no corner section's element holds, over the hulls of the cells whose
          // corner sections may miss some of theirs, and last the pixels still unresolved, in
          // every cell around them (the per-pixel types: hexahedra, wedges, pyramids).
          if (!m_hulls.empty())
            for_each_polygon_span<HullSection>(
                m_hulls, m_hull_row_start, m_hull_row_items, row, width,
                [&](std::int32_t hull, std::int64_t begin, std::int64_t end) {
                  const HullSection& h = m_hulls[static_cast<std::size_t>(hull)];
                  const CrossSection& s = m_sections[static_cast<std::size_t>(h.section)];
                  const SpanSource source = h.folded ? SpanSource::FoldedHull : SpanSource::Hull;
                  within_field(options, row, begin, end, [&](std::int64_t b, std::int64_t e) {
                    visit_element(m_mesh.element_type(static_cast<std::size_t>(s.element)), [&](auto element) {
                      fill_curved_span<decltype(element)>(sampler, s, source, row, b, e, options, image, stats,
                                                          rest_positions.data(), claims);
                    });
                  });
                },
                field_begin, field_end);
          if (has_per_pixel_cells)
            for (std::int64_t i = 0; i < width; ++i)
              if (claims[i] == kUnresolvedClaim)
                locate_unresolved_pixel(sampler, row, i, options, image, stats, rest_positions.data(), claims);
          for (std::int64_t i = 0; i < width; ++i) {
            if (claims[i] != kUnresolvedClaim) continue;
            const std::int64_t pixel = row * width + i;
            ++stats.unresolved_pixels;
            if (stats.first_unresolved.size() < 16) stats.first_unresolved.push_back(pixel);
            image.intensity[static_cast<std::size_t>(pixel)] = options.background;
            for (auto& further : image.further_intensities)
              further[static_cast<std::size_t>(pixel)] = options.background;
            if (options.element_ids) image.element_ids[static_cast<std::size_t>(pixel)] = kUnresolvedPixel;
          }
          if (m_volumes.size() > 1) fill_further(0, row, 0, width, rest_positions.data(), nullptr);
        }
        if (batch_rows && row_begin_used < row_end_used)
          within_field(options, row, row_begin_used, row_end_used, [&](std::int64_t b, std::int64_t e) {
            detail::sample_points(sampler, index_x, index_y, index_z, b, e, intensity);
          });
        if (clear_after) {
          const std::int64_t first = std::min(row_begin_used, width), last = std::max(first, row_end_used);
          std::fill(intensity, intensity + first, options.background);
          std::fill(intensity + last, intensity + width, options.background);
        }
      }
    };
    // Per-pixel undeforming costs more where Newton works harder: chunks of rows are handed out
    // as threads come free. Affine maps cost about the same per pixel: each thread takes one
    // band of rows, so that it reads the sections of its band only, and not every section
    // through the other core's cache, as interleaved chunks did (docs/benchmarks.md).
    if (per_pixel) {
      parallel_for(height, options.threads, kRowChunk, fill_rows);
      return;
    }
    split_rows_into_bands(resolve_thread_count(options.threads), options);
    parallel_for(static_cast<std::int64_t>(m_row_bands.size()) - 1, options.threads, 1,
                 [&](std::int64_t band_begin, std::int64_t band_end) {
                   for (std::int64_t b = band_begin; b < band_end; ++b)
                     for (std::int64_t r = m_row_bands[b]; r < m_row_bands[b + 1]; r += kRowChunk)
                       fill_rows(r, std::min(r + kRowChunk, m_row_bands[b + 1]));
                 });
  });
  for (const ChunkStats& chunk : chunk_stats) {
    const SliceStats& c = chunk.stats;
    m_stats.pixels_inside += c.pixels_inside;
    m_stats.hull_pixels += c.hull_pixels;
    m_stats.newton_iterations += c.newton_iterations;
    m_stats.max_newton_iterations = std::max(m_stats.max_newton_iterations, c.max_newton_iterations);
    m_stats.reassigned_pixels += c.reassigned_pixels;
    m_stats.unresolved_pixels += c.unresolved_pixels;
    for (std::int64_t p : c.first_unresolved)
      if (m_stats.first_unresolved.size() < 16) m_stats.first_unresolved.push_back(p);
  }
}

void Slicer::add_sample_stats(SliceStats& total) const {
  total.cut_elements += m_stats.cut_elements;
  total.visited_elements += m_stats.visited_elements;
  total.inverted_elements += m_stats.inverted_elements;
  total.hull_searched_elements += m_stats.hull_searched_elements;
  total.hull_pixels += m_stats.hull_pixels;
  total.section_rows += m_stats.section_rows;
  total.newton_iterations += m_stats.newton_iterations;
  total.max_newton_iterations = std::max(total.max_newton_iterations, m_stats.max_newton_iterations);
  total.reassigned_pixels += m_stats.reassigned_pixels;
  total.unresolved_pixels += m_stats.unresolved_pixels;
  for (std::int32_t e : m_stats.first_inverted)
    if (total.first_inverted.size() < 16) total.first_inverted.push_back(e);
  for (std::int64_t p : m_stats.first_unresolved)
    if (total.first_unresolved.size() < 16) total.first_unresolved.push_back(p);
}

void Slicer::fuse_slab(const ImagePlane& plane, std::span<const Vec3> deformed_nodes, const SliceOptions& options,
                       SliceImage& image) {
  const Slab& slab = options.slab;
  const std::int64_t n = plane.num_pixels(), width = plane.size[0];
  const std::size_t layers = m_volumes.size();
  prepare_image(plane, options, layers, image);
  // Start from "outside" everywhere; max and min start from the identity of their reduction.
  SliceOptions start = options;
  if (slab.mode != SlabMode::Mean)
    start.background =
        slab.mode == SlabMode::Max ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
  parallel_for(plane.size[1], options.threads, kRowChunk, [&](std::int64_t row_begin, std::int64_t row_end) {
    for (std::int64_t row = row_begin; row < row_end; ++row) clear_row(start, width, row, image);
  });
  m_slab_covered.assign(static_cast<std::size_t>(n), 0);
  if (slab.mode == SlabMode::Mean) m_slab_sum.assign(static_cast<std::size_t>(n) * layers, 0.0);
  double weight_sum = 0.0;
  SliceStats total;
  const Vec3 normal = plane.normal();
  for (int k = 0; k < slab.samples; ++k) {
    const double w = slab.weights.empty() ? 1.0 : slab.weights[static_cast<std::size_t>(k)];
    weight_sum += w;
    const SlabPass pass{slab.mode, w, k == slab.samples / 2, m_slab_sum.data(), m_slab_covered.data()};
    ImagePlane sample_plane = plane;
    sample_plane.origin = plane.origin + slab.offset(k) * normal;
    slice_plane(sample_plane, deformed_nodes, options, image, &pass);
    // Folded elements overlap, so one sample could cover a pixel twice: slice such a slab sample
    // by sample instead, which keeps it equal to separate slices reduced by hand.
    if (m_stats.inverted_elements > 0) {
      reduce_slab(plane, deformed_nodes, options, image);
      return;
    }
    add_sample_stats(total);
  }
  // A pixel is inside only where every sample covered it; the others get what a plain slice
  // gives outside the mesh (those outside the field of view kept theirs from the start).
  const auto samples = static_cast<std::uint16_t>(slab.samples);
  std::int64_t inside = 0;
  std::vector<std::int64_t>& inside_per_chunk = m_inside_per_chunk;
  inside_per_chunk.assign(static_cast<std::size_t>((plane.size[1] + kRowChunk - 1) / kRowChunk), 0);
  parallel_for(plane.size[1], options.threads, kRowChunk, [&](std::int64_t row_begin, std::int64_t row_end) {
    std::int64_t& count = inside_per_chunk[static_cast<std::size_t>(row_begin / kRowChunk)];
    for (std::int64_t p = row_begin * width; p < row_end * width; ++p) {
      const auto q = static_cast<std::size_t>(p);
      if (m_slab_covered[q] == samples) {
        ++count;
        if (slab.mode == SlabMode::Mean)
          for (std::size_t v = 0; v < layers; ++v)
            (v == 0 ? image.intensity : image.further_intensities[v - 1])[q] =
                static_cast<float>(m_slab_sum[v * static_cast<std::size_t>(n) + q] / weight_sum);
        continue;
      }
      if (options.field_of_view != nullptr && !options.field_of_view->contains(p % width, p / width)) continue;
      for (std::size_t v = 0; v < layers; ++v)
        (v == 0 ? image.intensity : image.further_intensities[v - 1])[q] = options.background;
      if (options.element_ids) image.element_ids[q] = kOutsideMesh;
      if (options.rest_points)
        Eigen::Map<Vec3>(image.rest_points.data() + 3 * p).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  });
  for (std::int64_t c : inside_per_chunk) inside += c;
  total.pixels_inside = inside;
  m_stats = std::move(total);
}

void Slicer::reduce_slab(const ImagePlane& plane, std::span<const Vec3> deformed_nodes, const SliceOptions& options,
                         SliceImage& image) {
  const Slab& slab = options.slab;
  const int central = slab.samples / 2;
  const std::int64_t n = plane.num_pixels();
  const std::size_t layers = m_volumes.size();
  prepare_image(plane, options, layers, image);
  const auto layer = [](SliceImage& im, std::size_t v) -> std::vector<float>& {
    return v == 0 ? im.intensity : im.further_intensities[v - 1];
  };
  m_slab_id.assign(static_cast<std::size_t>(n), std::numeric_limits<std::int32_t>::max());
  if (slab.mode == SlabMode::Mean) m_slab_sum.assign(static_cast<std::size_t>(n) * layers, 0.0);
  double weight_sum = 0.0;
  bool first_taken = false;
  SliceStats total;
  SliceOptions sample_options = options;
  sample_options.slab = {};
  sample_options.element_ids = true;
  const Vec3 normal = plane.normal();
  for (int k = 0; k < slab.samples; ++k) {
    const double w = slab.weights.empty() ? 1.0 : slab.weights[static_cast<std::size_t>(k)];
    const bool counts = slab.mode == SlabMode::Mean || w > 0.0;
    sample_options.rest_points = options.rest_points && k == central;
    ImagePlane sample_plane = plane;
    sample_plane.origin = plane.origin + slab.offset(k) * normal;
    slice_plane(sample_plane, deformed_nodes, sample_options, m_slab_sample);
    add_sample_stats(total);
    weight_sum += w;
    // Ids: the central sample's where every sample is inside, else the most telling reason
    // (-3 outside the field, then -2 unresolved, then -1 outside the mesh) as the minimum.
    const std::int32_t* ids = m_slab_sample.element_ids.data();
    parallel_for(plane.size[1], options.threads, kRowChunk, [&](std::int64_t row_begin, std::int64_t row_end) {
      const std::int64_t begin = row_begin * plane.size[0], end = row_end * plane.size[0];
      std::int32_t* id = m_slab_id.data();
      for (std::int64_t p = begin; p < end; ++p) {
        if (ids[p] < 0)
          id[p] = std::min(id[p], ids[p]);
        else if (k == central && id[p] >= 0)
          id[p] = ids[p];
      }
      for (std::size_t v = 0; v < layers; ++v) {
        const float* in = layer(m_slab_sample, v).data();
        float* out = layer(image, v).data();
        if (slab.mode == SlabMode::Mean) {
          double* sum = m_slab_sum.data() + v * static_cast<std::size_t>(n);
          for (std::int64_t p = begin; p < end; ++p) sum[p] += w * in[p];
        } else if (counts && !first_taken) {
          std::copy(in + begin, in + end, out + begin);
        } else if (counts && slab.mode == SlabMode::Max) {
          for (std::int64_t p = begin; p < end; ++p) out[p] = std::max(out[p], in[p]);
        } else if (counts) {
          for (std::int64_t p = begin; p < end; ++p) out[p] = std::min(out[p], in[p]);
        }
      }
    });
    first_taken = first_taken || counts;
    if (options.rest_points && k == central) image.rest_points = m_slab_sample.rest_points;
  }
  // Pixels some sample missed get what a plain slice gives there; the others their reduction.
  parallel_for(plane.size[1], options.threads, kRowChunk, [&](std::int64_t row_begin, std::int64_t row_end) {
    for (std::int64_t p = row_begin * plane.size[0]; p < row_end * plane.size[0]; ++p) {
      const std::int32_t id = m_slab_id[static_cast<std::size_t>(p)];
      const float missed = id == kOutsideFieldOfView ? options.outside_field_value : options.background;
      for (std::size_t v = 0; v < layers; ++v) {
        float& out = layer(image, v)[static_cast<std::size_t>(p)];
        if (id < 0)
          out = missed;
        else if (slab.mode == SlabMode::Mean)
          out = static_cast<float>(m_slab_sum[v * static_cast<std::size_t>(n) + static_cast<std::size_t>(p)] /
                                   weight_sum);
      }
      if (options.element_ids) image.element_ids[static_cast<std::size_t>(p)] = id;
      if (options.rest_points && id < 0)
        Eigen::Map<Vec3>(image.rest_points.data() + 3 * p).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  });
  total.pixels_inside = std::count_if(m_slab_id.begin(), m_slab_id.end(), [](std::int32_t id) { return id >= 0; });
  m_stats = std::move(total);
}

void SliceOptions::validate() const {
  slab.validate();
  if (!(map_tolerance_mm >= kMinMapTolerance && map_tolerance_mm <= kMaxMapTolerance))
    throw InputError(fmt::format("map tolerance: must lie in [{:g}, {:g}] mm, got {:g}", kMinMapTolerance,
                                 kMaxMapTolerance, map_tolerance_mm));
}

void Slab::validate() const {
  constexpr int kMaxSamples = 4096;
  if (samples < 1 || samples > kMaxSamples)
    throw InputError(fmt::format("slab: samples must lie in [1, {}], got {}", kMaxSamples, samples));
  if (!std::isfinite(thickness_mm) || thickness_mm < 0.0)
    throw InputError(fmt::format("slab: thickness must be a finite number >= 0 mm, got {}", thickness_mm));
  if (thickness_mm > 0.0 && samples < 2)
    throw InputError(fmt::format("slab: a {} mm slab needs at least 2 samples", thickness_mm));
  if (weights.empty()) return;
  if (weights.size() != static_cast<std::size_t>(samples))
    throw InputError(fmt::format("slab: {} weights for {} samples", weights.size(), samples));
  double sum = 0.0;
  for (double w : weights) {
    if (!std::isfinite(w) || w < 0.0) throw InputError(fmt::format("slab: weights must be finite and >= 0, got {}", w));
    sum += w;
  }
  if (!(sum > 0.0)) throw InputError("slab: the weights must not all be zero");
}

double Slab::offset(int k) const {
  return samples > 1 ? thickness_mm * (static_cast<double>(k) / static_cast<double>(samples - 1) - 0.5) : 0.0;
}

void affine_reslice(const Volume& volume, const ImagePlane& plane, const SliceOptions& options, SliceImage& image) {
  plane.validate("image plane");
  check_field_of_view(plane, options);
  if (options.slab.samples > 1) throw InputError("affine_reslice: slabs are not supported; use Slicer");
  prepare_image(plane, options, 1, image);
  const VolumeGeometry& g = volume.geometry();
  const Mat3 index_from_world = g.index_from_world_linear();
  const Vec3 at_origin = index_from_world * (plane.origin - g.origin);
  const Vec3 per_i = index_from_world * (plane.spacing[0] * plane.u);
  const Vec3 per_j = index_from_world * (plane.spacing[1] * plane.v);
  const std::int64_t width = plane.size[0];
  with_sampler(volume, options.interpolation, options.background, [&](const auto sampler) {
    parallel_for(plane.size[1], options.threads, kRowChunk, [&](std::int64_t row_begin, std::int64_t row_end) {
      for (std::int64_t row = row_begin; row < row_end; ++row) {
        float* intensity = image.intensity.data() + row * width;
        const Vec3 row_index = at_origin + static_cast<double>(row) * per_j;
        if (options.field_of_view != nullptr) clear_row(options, width, row, image);
        within_field(options, row, 0, width, [&](std::int64_t begin, std::int64_t end) {
          fill_span(sampler, row_index, per_i, begin, end, intensity);
          if (options.element_ids)
            std::fill_n(image.element_ids.begin() + row * width + begin, end - begin, kOutsideMesh);
          if (options.rest_points) {
            double* rest = image.rest_points.data() + 3 * (row * width);
            for (std::int64_t i = begin; i < end; ++i)
              Eigen::Map<Vec3>(rest + 3 * i) = plane.pixel_centre(static_cast<double>(i), static_cast<double>(row));
          }
        });
      }
    });
  });
}

}  // namespace warpslice
