#pragma once
// Boundary conditions in node terms, shared by every deformation model. Units: mm and mN.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "warpslice/core/types.hpp"

namespace warpslice {

/// Displacement of one node; a component left empty stays free.
struct PrescribedDisplacement {
  std::int32_t node;
  std::array<std::optional<double>, 3> u;
};

struct NodalForce {
  std::int32_t node;
  Vec3 f;  ///< mN
};

struct BoundaryConditions {
  std::vector<std::int32_t> fixed;  ///< all three components zero
  std::vector<PrescribedDisplacement> prescribed;
  std::vector<NodalForce> forces;

  /// Throws InputError naming `source` for a node id outside [0, num_nodes), a non-finite value,
  /// or one component given two different values (fixed counts as 0).
  void validate(std::size_t num_nodes, const std::string& source) const;
  bool empty() const { return fixed.empty() && prescribed.empty() && forces.empty(); }
};

/// Per degree of freedom (3 per node): the prescribed value, if any. Throws as validate().
std::vector<std::optional<double>> prescribed_dofs(const BoundaryConditions& bc, std::size_t num_nodes,
                                                   const std::string& source);

}  // namespace warpslice
