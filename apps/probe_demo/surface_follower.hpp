#pragma once
// Where the tissue's surface lies under a probe, so that a probe sliding over a curved body keeps
// its contact: the rest mesh's boundary, intersected with the line along the beam through the
// face centre.
#include <array>
#include <optional>
#include <vector>

#include "warpslice/core/mesh.hpp"
#include "warpslice/core/types.hpp"

namespace warpslice::probe_demo {

class SurfaceFollower {
 public:
  /// The boundary faces of `mesh` at rest, as triangles (quadrilaterals split in two).
  explicit SurfaceFollower(const Mesh& mesh);

  /// The signed distance t along the unit `direction` from `origin` to a surface crossing where
  /// the line enters the body (origin + t direction on a face whose outward normal opposes the
  /// direction): the first one, or with `near` the one closest to t = near (a body that is not
  /// convex is entered more than once: the probe keeps to the part it is on); nullopt when the
  /// line misses the body.
  std::optional<double> entry_distance(const Vec3& origin, const Vec3& direction,
                                       std::optional<double> near = std::nullopt) const;

 private:
  struct Triangle {
    Vec3 a, ab, ac;
    Vec3 normal;  // outward, not normalized
  };
  std::vector<Triangle> m_triangles;
};

}  // namespace warpslice::probe_demo
