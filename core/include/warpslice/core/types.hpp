#pragma once
#include <Eigen/Dense>
#include <array>
#include <cstdint>

namespace warpslice {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Index3 = std::array<std::int64_t, 3>;

}  // namespace warpslice
