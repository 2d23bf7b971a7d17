#pragma once
// Closed triangle surfaces from STL (ASCII or binary), OBJ, OFF and PLY files, read through
// OpenMesh: the input a tetrahedral mesher needs to fill a volume.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "warpslice/core/isolated_call.hpp"
#include "warpslice/core/types.hpp"

namespace warpslice {

struct TriangleSurface {
  std::vector<Vec3> points;
  std::vector<std::array<std::int32_t, 3>> triangles;  ///< polygons of the file split into fans
  std::string source;                                  ///< the file, for messages
};

/// Reads a surface by its extension (.stl, .obj, .off, .ply; case ignored) and checks that it can
/// bound a volume: every coordinate finite, no triangle without area, every edge shared by
/// exactly two triangles of opposite orientation (closed, manifold, consistently oriented), and
/// a non-zero enclosed volume. Throws InputError naming the file and the first offending
/// triangle, edge or point. Self-intersection is not checked here: the mesher reports it.
/// OpenMesh reads the file in a child process within `limits` (see isolated_call.hpp).
TriangleSurface read_surface_file(const std::filesystem::path& path, const IsolationLimits& limits = {});

/// The volume enclosed by a closed surface, positive when its triangles face outward.
double enclosed_volume(const TriangleSurface& surface);

}  // namespace warpslice
