#pragma once
// Meshes and volumes that tests generate with fixed seeds, and brute-force references.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "warpslice/core/mesh.hpp"
#include "warpslice/core/volume.hpp"
#include "warpslice/elements/tet4.hpp"

namespace warpslice::testing {

/// Kuhn triangulation of an nx x ny x nz grid of cubes of side `h` from `origin`: six tets per
/// cube around its main diagonal; conforming across cubes. Optional node jitter (fraction of h).
template <class Keep>
inline Mesh box_mesh_if(int nx, int ny, int nz, double h, Vec3 origin, double jitter, std::uint64_t seed, Keep keep) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * h, jitter * h);
  std::vector<Vec3> nodes;
  auto id = [&](int i, int j, int k) { return static_cast<std::int32_t>(i + (nx + 1) * (j + (ny + 1) * k)); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        Vec3 x = origin + h * Vec3(i, j, k);
        const bool interior = i > 0 && i < nx && j > 0 && j < ny && k > 0 && k < nz;
        if (jitter > 0 && interior) x += Vec3(u(rng), u(rng), u(rng));
        nodes.push_back(x);
      }
  std::vector<Mesh::Tet> tets;
  // Paths from corner 0 to corner 7 through the cube's vertices, one per axis permutation.
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!keep(i, j, k)) continue;
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          Mesh::Tet t;
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          tets.push_back(t);
        }
      }
  // Drop nodes no kept cube uses.
  std::vector<std::int32_t> remap(nodes.size(), -1);
  std::vector<Vec3> used;
  for (auto& t : tets)
    for (auto& n : t) {
      if (remap[n] < 0) {
        remap[n] = static_cast<std::int32_t>(used.size());
        used.push_back(nodes[n]);
      }
      n = remap[n];
    }
  return Mesh(std::move(used), std::move(tets), "box mesh");
}

inline Mesh box_mesh(int nx, int ny, int nz, double h = 1.0, Vec3 origin = Vec3::Zero(), double jitter = 0.0,
                     std::uint64_t seed = 1) {
  return box_mesh_if(nx, ny, nz, h, origin, jitter, seed, [](int, int, int) { return true; });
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

}  // namespace warpslice::testing
