#pragma once
// Closed surfaces written as STL, OBJ, OFF and PLY by hand, for the surface reader and mesher
// tests: a cube of side 2 from the origin (quads, outward), and an icosphere (triangles).
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "warpslice/core/types.hpp"

namespace warpslice::testing {

struct PolygonSoup {
  std::vector<Vec3> points;
  std::vector<std::vector<int>> faces;  // outward (counter-clockwise seen from outside)
};

inline PolygonSoup cube_soup(double side = 2.0) {
  PolygonSoup s;
  for (int k = 0; k < 8; ++k) {
    const int x = (k == 1 || k == 2 || k == 5 || k == 6), y = (k == 2 || k == 3 || k == 6 || k == 7), z = k >= 4;
    s.points.emplace_back(side * x, side * y, side * z);
  }
  s.faces = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
  return s;
}

/// An icosahedron subdivided `levels` times and pushed onto a sphere of `radius` about `centre`.
inline PolygonSoup icosphere(int levels, double radius, const Vec3& centre = Vec3::Zero()) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> p = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& v : p) v.normalize();
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> middle;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      if (auto it = middle.find(key); it != middle.end()) return it->second;
      p.push_back((p[a] + p[b]).normalized());
      return middle[key] = static_cast<int>(p.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& [a, b, c] : f) {
      const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.insert(next.end(), {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
    }
    f = next;
  }
  PolygonSoup s;
  for (const Vec3& v : p) s.points.push_back(centre + radius * v);
  for (const auto& [a, b, c] : f) s.faces.push_back({a, b, c});
  return s;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Points as "x y z" lines, then faces as "n v0 v1 ..." lines: the body of OFF and ASCII PLY.
inline std::string counted_lines(const PolygonSoup& s) {
  std::string out;
  for (const Vec3& p : s.points) out += fmt::format("{} {} {}\n", p.x(), p.y(), p.z());
  for (const auto& f : s.faces) {
    out += fmt::format("{}", f.size());
    for (int v : f) out += fmt::format(" {}", v);
    out += "\n";
  }
  return out;
}

inline std::string off_text(const PolygonSoup& s) {
  return fmt::format("OFF\n{} {} 0\n", s.points.size(), s.faces.size()) + counted_lines(s);
}

inline std::string obj_text(const PolygonSoup& s) {
  std::string out = "# warpslice test surface\n";
  for (const Vec3& p : s.points) out += fmt::format("v {} {} {}\n", p.x(), p.y(), p.z());
  for (const auto& f : s.faces) {
    out += "f";
    for (int v : f) out += fmt::format(" {}", v + 1);
    out += "\n";
  }
  return out;
}

inline std::string ply_text(const PolygonSoup& s) {
  std::string out = fmt::format(
      "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\n"
      "property double z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
      s.points.size(), s.faces.size());
  return out + counted_lines(s);
}

inline std::vector<std::array<int, 3>> fan_triangles(const PolygonSoup& s) {
  std::vector<std::array<int, 3>> t;
  for (const auto& f : s.faces)
    for (std::size_t k = 1; k + 1 < f.size(); ++k) t.push_back({f[0], f[k], f[k + 1]});
  return t;
}

inline std::string stl_ascii_text(const PolygonSoup& s) {
  std::string out = "solid warpslice\n";
  for (const auto& [a, b, c] : fan_triangles(s)) {
    const Vec3 n = (s.points[b] - s.points[a]).cross(s.points[c] - s.points[a]).normalized();
    out += fmt::format("facet normal {} {} {}\n outer loop\n", n.x(), n.y(), n.z());
    for (int v : {a, b, c})
      out += fmt::format("  vertex {} {} {}\n", s.points[v].x(), s.points[v].y(), s.points[v].z());
    out += " endloop\nendfacet\n";
  }
  return out + "endsolid warpslice\n";
}

inline std::string stl_binary_bytes(const PolygonSoup& s) {
  std::string out(80, ' ');
  const auto triangles = fan_triangles(s);
  const auto count = static_cast<std::uint32_t>(triangles.size());
  out.append(reinterpret_cast<const char*>(&count), 4);
  auto put = [&](const Vec3& v) {
    for (int a = 0; a < 3; ++a) {
      const auto f = static_cast<float>(v[a]);
      out.append(reinterpret_cast<const char*>(&f), 4);
    }
  };
  for (const auto& [a, b, c] : triangles) {
    put((s.points[b] - s.points[a]).cross(s.points[c] - s.points[a]).normalized());
    put(s.points[a]), put(s.points[b]), put(s.points[c]);
    out.append(2, '\0');
  }
  return out;
}

}  // namespace warpslice::testing
