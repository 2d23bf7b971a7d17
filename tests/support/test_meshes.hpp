#pragma once
// Meshes and volumes that tests generate with fixed seeds, and brute-force references.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "warpslice/core/image_plane.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/core/volume.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

namespace warpslice::testing {

/// The same mesh with its interior nodes moved by up to `amount` mm along each axis (seeded).
inline Mesh jittered(const Mesh& regular, double amount, std::uint64_t seed) {
  if (amount <= 0.0) return regular;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  std::vector<Vec3> nodes(regular.rest_nodes().begin(), regular.rest_nodes().end());
  const auto boundary = regular.boundary_nodes();
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const Vec3 shift(u(rng), u(rng), u(rng));
    if (!std::binary_search(boundary.begin(), boundary.end(), static_cast<std::int32_t>(n))) nodes[n] += shift;
  }
  return Mesh(std::move(nodes), regular.element_type(), {regular.connectivity().begin(), regular.connectivity().end()},
              "jittered box mesh");
}

/// Kuhn box mesh (six tets per cube, conforming) of cubes of side `h`, with interior nodes
/// jittered by up to `jitter` * h; `keep(i, j, k)` drops cubes.
template <class Keep>
inline Mesh box_mesh_if(int nx, int ny, int nz, double h, Vec3 origin, double jitter, std::uint64_t seed, Keep keep) {
  return jittered(structured_tet_mesh({nx, ny, nz}, Vec3::Constant(h), origin, keep), jitter * h, seed);
}

inline Mesh box_mesh(int nx, int ny, int nz, double h = 1.0, Vec3 origin = Vec3::Zero(), double jitter = 0.0,
                     std::uint64_t seed = 1) {
  return box_mesh_if(nx, ny, nz, h, origin, jitter, seed, [](int, int, int) { return true; });
}

/// Hexahedral box mesh of cubes of side `h` with interior nodes jittered by up to `jitter` * h.
inline Mesh hex_box_mesh(int nx, int ny, int nz, double h = 1.0, Vec3 origin = Vec3::Zero(), double jitter = 0.0,
                         std::uint64_t seed = 1) {
  return jittered(structured_hex_mesh({nx, ny, nz}, Vec3::Constant(h), origin), jitter * h, seed);
}

/// An image plane of n x n pixels of `spacing` mm centred on `centre`, spanned by u and the part
/// of v orthogonal to it.
inline ImagePlane plane_through(const Vec3& centre, const Vec3& u, const Vec3& v, double spacing, std::int64_t n) {
  ImagePlane p;
  p.u = u.normalized();
  p.v = (v - v.dot(p.u) * p.u).normalized();
  p.spacing = {spacing, spacing};
  p.size = {n, n};
  p.origin = centre - 0.5 * spacing * double(n - 1) * (p.u + p.v);
  return p;
}

/// Rest nodes moved by a smooth nonlinear field: three sine waves of random direction, wave
/// number `wave_number` (1/mm) and amplitude `amplitude` (mm).
inline std::vector<Vec3> smooth_deformation(const Mesh& mesh, std::mt19937_64& rng, double amplitude,
                                            double wave_number = 1.5) {
  std::uniform_real_distribution<double> phase(0, 6.283185307179586);
  std::normal_distribution<double> normal;
  Vec3 k[3], a[3];
  double phi[3];
  for (int m = 0; m < 3; ++m) {
    k[m] = Vec3(normal(rng), normal(rng), normal(rng)).normalized() * wave_number;
    a[m] = Vec3(normal(rng), normal(rng), normal(rng)).normalized() * amplitude;
    phi[m] = phase(rng);
  }
  std::vector<Vec3> x;
  for (const Vec3& X : mesh.rest_nodes()) {
    Vec3 u = Vec3::Zero();
    for (int m = 0; m < 3; ++m) u += a[m] * std::sin(k[m].dot(X) + phi[m]);
    x.push_back(X + u);
  }
  return x;
}

/// A float volume of random values, with the given geometry.
inline Volume random_volume(const VolumeGeometry& g, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 100.0f);
  std::vector<float> v(static_cast<std::size_t>(g.num_voxels()));
  for (float& x : v) x = u(rng);
  return Volume(g, std::move(v), "random volume");
}

/// Smallest barycentric coordinate of p in tet e of the deformed mesh (>= 0 inside).
inline double min_barycentric(const Mesh& mesh, std::span<const Vec3> x, std::int32_t e, const Vec3& p) {
  const auto& t = mesh.tets()[e];
  return Tet4::barycentric(p, x[t[0]], x[t[1]], x[t[2]], x[t[3]]).minCoeff();
}

/// Distance from p to triangle (a, b, c).
inline double distance_to_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, n = ab.cross(ac);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const Vec3 q = p - n * (n.dot(p - a) / n2);
    const double u = (b - q).cross(c - q).dot(n), v = (c - q).cross(a - q).dot(n), w = (a - q).cross(b - q).dot(n);
    if (u >= 0 && v >= 0 && w >= 0) return (p - q).norm();
  }
  auto segment = [&](const Vec3& s0, const Vec3& s1) {
    const Vec3 d = s1 - s0;
    const double t = d.squaredNorm() > 0 ? std::clamp((p - s0).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return (p - (s0 + t * d)).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

/// Distance from p to the deformed mesh boundary.
inline double distance_to_boundary(const Mesh& mesh, std::span<const Vec3> x, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const BoundaryFace& bf : mesh.boundary_faces()) {
    const auto& t = mesh.tets()[bf.element];
    const auto& f = Tet4::kFaces[bf.face];
    best = std::min(best, distance_to_triangle(p, x[t[f[0]]], x[t[f[1]]], x[t[f[2]]]));
  }
  return best;
}

/// The area of a mesh's boundary faces (a quadrilateral as two triangles; planar faces exact).
inline double boundary_area(const Mesh& mesh) {
  double area = 0.0;
  const auto x = mesh.rest_nodes();
  for (const BoundaryFace& f : mesh.boundary_faces()) {
    const auto c = mesh.face_corners(f.element, f.face);
    area += 0.5 * (x[c[2]] - x[c[0]]).cross(x[c[1]] - x[c[0]]).norm();
    if (c[3] >= 0) area += 0.5 * (x[c[3]] - x[c[0]]).cross(x[c[2]] - x[c[0]]).norm();
  }
  return area;
}

/// A random float volume of n^3 voxels spanning the mesh's rest bounds.
inline Volume random_volume_over(const Mesh& mesh, std::int64_t n, std::uint64_t seed = 7) {
  const auto [lo, hi] = mesh.rest_bounds();
  VolumeGeometry g;
  g.size = {n, n, n};
  g.origin = lo;
  g.spacing = (hi - lo) / double(n - 1);
  return random_volume(g, seed);
}

}  // namespace warpslice::testing
