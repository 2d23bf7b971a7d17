#include "warpslice/core/probe_pose.hpp"

#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

void ProbePose::validate(const std::string& source) const {
  if (!centre.allFinite() || !axis.allFinite() || !lateral.allFinite())
    throw InputError(fmt::format("{}: probe centre, axis and lateral must be finite numbers", source));
  constexpr double kTolerance = 1e-6;
  if (std::abs(axis.norm() - 1.0) > kTolerance || std::abs(lateral.norm() - 1.0) > kTolerance)
    throw InputError(
        fmt::format("{}: probe axis and lateral must be unit vectors, got |axis| = {:.9g}, "
                    "|lateral| = {:.9g}",
                    source, axis.norm(), lateral.norm()));
  if (std::abs(axis.dot(lateral)) > kTolerance)
    throw InputError(fmt::format("{}: probe axis and lateral must be orthogonal, got axis.lateral = {:.3g}", source,
                                 axis.dot(lateral)));
}

}  // namespace warpslice
