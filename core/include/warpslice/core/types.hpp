#pragma once
#include <array>
#include <cstdint>
#include <Eigen/Dense>

namespace warpslice {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index3 = std::array<std::int64_t, 3>;

}  // namespace warpslice
