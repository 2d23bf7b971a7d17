#pragma once
// Random probe poses for tests: a uniformly random orthonormal frame, the face within 50 mm of
// the origin.
#include <random>

#include "warpslice/core/probe_pose.hpp"

namespace warpslice::testing {

inline ProbePose random_pose(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  const Vec3 axis = Vec3(g(rng), g(rng), g(rng)).normalized();
  Vec3 lateral = Vec3(g(rng), g(rng), g(rng));
  lateral = (lateral - lateral.dot(axis) * axis).normalized();
  std::uniform_real_distribution<double> c(-50.0, 50.0);
  return {Vec3(c(rng), c(rng), c(rng)), axis, lateral};
}

}  // namespace warpslice::testing
