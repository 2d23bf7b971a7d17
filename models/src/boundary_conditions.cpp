#include "warpslice/models/boundary_conditions.hpp"

#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

std::vector<std::optional<double>> prescribed_dofs(const BoundaryConditions& bc, std::size_t num_nodes,
                                                   const std::string& source) {
  std::vector<std::optional<double>> dofs(3 * num_nodes);
  auto check_node = [&](std::int32_t n, const char* what) {
    if (n < 0 || static_cast<std::size_t>(n) >= num_nodes)
      throw InputError(
          fmt::format("{}: {} node {} is out of range (the mesh has nodes 0 to {})", source, what, n, num_nodes - 1));
  };
  auto set = [&](std::int32_t n, int axis, double value, const char* what) {
    if (!std::isfinite(value))
      throw InputError(fmt::format("{}: {} displacement of node {} is not finite", source, what, n));
    auto& dof = dofs[3 * static_cast<std::size_t>(n) + axis];
    if (dof && *dof != value)
      throw InputError(fmt::format("{}: node {} component {} is constrained twice, to {} and to {}", source, n,
                                   "xyz"[axis], *dof, value));
    dof = value;
  };
  for (std::int32_t n : bc.fixed) {
    check_node(n, "fixed");
    for (int a = 0; a < 3; ++a) set(n, a, 0.0, "fixed");
  }
  for (const PrescribedDisplacement& p : bc.prescribed) {
    check_node(p.node, "prescribed");
    for (int a = 0; a < 3; ++a)
      if (p.u[a]) set(p.node, a, *p.u[a], "prescribed");
  }
  for (const NodalForce& f : bc.forces) {
    check_node(f.node, "loaded");
    if (!f.f.allFinite()) throw InputError(fmt::format("{}: the force on node {} is not finite", source, f.node));
  }
  return dofs;
}

void BoundaryConditions::validate(std::size_t num_nodes, const std::string& source) const {
  prescribed_dofs(*this, num_nodes, source);
}

}  // namespace warpslice
