#pragma once
// The one interface every deformation source implements: the slicer only ever sees node
// displacements, so any source (prescribed, analytic, FEM, mass-spring) drives it.
#include <span>
#include <string>
#include <vector>

#include "warpslice/core/mesh.hpp"

namespace warpslice {

class DeformationSource {
 public:
  virtual ~DeformationSource() = default;
  virtual std::string name() const = 0;
  /// Displacement u of every mesh node for the current state; `u` has one entry per node.
  virtual void displacements(const Mesh& mesh, std::span<Vec3> u) const = 0;

  /// Deformed positions x = X0 + u.
  std::vector<Vec3> deformed_nodes(const Mesh& mesh) const;
};

}  // namespace warpslice
