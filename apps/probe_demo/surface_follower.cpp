#include "surface_follower.hpp"

#include <cmath>
#include <limits>

namespace warpslice::probe_demo {

SurfaceFollower::SurfaceFollower(const Mesh& mesh) {
  const auto x = mesh.rest_nodes();
  for (const BoundaryFace& f : mesh.boundary_faces()) {
    const auto c = mesh.face_corners(f.element, f.face);
    const int corners = c[3] < 0 ? 3 : 4;
    // The element's centroid lies inside: the outward normal points away from it.
    Vec3 centroid = Vec3::Zero();
    const auto nodes = mesh.element_nodes(static_cast<std::size_t>(f.element));
    const int count = mesh.corners_per_element(static_cast<std::size_t>(f.element));
    for (int k = 0; k < count; ++k) centroid += x[static_cast<std::size_t>(nodes[k])];
    centroid /= count;
    for (int t = 0; t < corners - 2; ++t) {
      Triangle tri;
      tri.a = x[static_cast<std::size_t>(c[0])];
      tri.ab = x[static_cast<std::size_t>(c[t + 1])] - tri.a;
      tri.ac = x[static_cast<std::size_t>(c[t + 2])] - tri.a;
      tri.normal = tri.ab.cross(tri.ac);
      if (tri.normal.dot(tri.a - centroid) < 0) tri.normal = -tri.normal;
      m_triangles.push_back(tri);
    }
  }
}

std::optional<double> SurfaceFollower::entry_distance(const Vec3& origin, const Vec3& direction,
                                                      std::optional<double> near) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Triangle& tri : m_triangles) {
    if (!(tri.normal.dot(direction) < 0)) continue;  // leaving the body, or grazing it
    // Moeller-Trumbore, with a small tolerance on the edges so that a line through a shared edge
    // of two triangles is not lost between them.
    const Vec3 p = direction.cross(tri.ac);
    const double det = tri.ab.dot(p);
    if (std::abs(det) < 1e-300) continue;
    const Vec3 s = origin - tri.a;
    const double u = s.dot(p) / det;
    if (u < -1e-9 || u > 1 + 1e-9) continue;
    const Vec3 q = s.cross(tri.ab);
    const double v = direction.dot(q) / det;
    if (v < -1e-9 || u + v > 1 + 1e-9) continue;
    const double t = tri.ac.dot(q) / det;
    if (near ? std::abs(t - *near) < std::abs(best - *near) : t < best) best = t;
  }
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

}  // namespace warpslice::probe_demo
