#include "warpslice/core/image_plane.hpp"

#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

void ImagePlane::validate(const std::string& source) const {
  if (!origin.allFinite() || !u.allFinite() || !v.allFinite() || !spacing.allFinite())
    throw InputError(fmt::format("{}: origin, u, v and spacing must be finite numbers", source));
  constexpr double kTolerance = 1e-6;
  if (std::abs(u.norm() - 1.0) > kTolerance || std::abs(v.norm() - 1.0) > kTolerance)
    throw InputError(
        fmt::format("{}: u and v must be unit vectors, got |u| = {:.9g}, |v| = {:.9g}", source, u.norm(), v.norm()));
  if (std::abs(u.dot(v)) > kTolerance)
    throw InputError(fmt::format("{}: u and v must be orthogonal, got u.v = {:.3g}", source, u.dot(v)));
  if (!(spacing[0] > 0.0) || !(spacing[1] > 0.0))
    throw InputError(fmt::format("{}: spacing must be positive, got [{}, {}]", source, spacing[0], spacing[1]));
  if (size[0] <= 0 || size[1] <= 0)
    throw InputError(fmt::format("{}: size must be positive, got [{}, {}]", source, size[0], size[1]));
  if (size[0] > kMaxPixels / size[1])
    throw InputError(
        fmt::format("{}: {} x {} pixels exceeds the limit of {} pixels", source, size[0], size[1], kMaxPixels));
}

}  // namespace warpslice
