#pragma once
// Tetrahedral meshing of a piecewise linear complex with TetGen (AGPL-3+; this target only).
#include <cstdint>
#include <functional>
#include <vector>

#include "warpslice/core/mesh.hpp"
#include "warpslice/meshing/surface_file.hpp"

namespace warpslice {

/// Closed surfaces bounding the domain, as planar polygonal facets over shared points.
struct PiecewiseLinearComplex {
  struct Facet {
    /// Polygons lying in one plane; further polygons inside the first embed segments (two
    /// vertices) or points (one vertex) in the facet, so that the mesh has nodes there.
    std::vector<std::vector<std::int32_t>> polygons;
  };
  struct Region {
    Vec3 seed;           ///< a point strictly inside the region
    std::int32_t label;  ///< becomes the elements' label (material id)
  };
  std::vector<Vec3> points;
  std::vector<Facet> facets;
  std::vector<Region> regions;
};

struct TetgenOptions {
  double max_radius_edge_ratio = 1.6;  ///< quality bound (TetGen switch q)
  double max_volume = 0.0;             ///< largest element volume in mm^3, 0 for none (switch a)
  /// 10-node tets (switch o2): a node at the middle of every edge, renumbered from TetGen's edge
  /// order to VTK's.
  bool quadratic = false;
  /// Called about twice a second with the seconds TetGen has run, for a progress display (TetGen
  /// reports no fraction done).
  std::function<void(double seconds)> waiting;
};

/// Throws InputError for invalid input (checked before TetGen sees it) and if TetGen fails.
/// TetGen runs in a child process, so a crash inside it cannot take the caller down.
Mesh tetrahedralize(const PiecewiseLinearComplex& plc, const TetgenOptions& options);

/// The volume inside a closed surface (read_surface_file checks it is closed), one facet per
/// triangle; errors name the surface's file.
Mesh tetrahedralize(const TriangleSurface& surface, const TetgenOptions& options);

}  // namespace warpslice
