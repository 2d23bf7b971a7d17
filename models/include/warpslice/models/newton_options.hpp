#pragma once
// How the nonlinear models (corotational FEM, mass-spring) iterate to equilibrium.

namespace warpslice {

/// Iteration control for the nonlinear models.
struct NewtonOptions {
  int max_iterations = 100;  ///< per load substep
  double tolerance = 1e-9;   ///< on the free-DOF force imbalance, relative to the load scale
};

}  // namespace warpslice
