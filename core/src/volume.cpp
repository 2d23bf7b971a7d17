#include "warpslice/core/volume.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"

namespace warpslice {

const char* voxel_type_name(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return "uint8";
    case VoxelType::Int16: return "int16";
    case VoxelType::UInt16: return "uint16";
    case VoxelType::Float32: return "float32";
  }
  return "unknown";
}

void VolumeGeometry::validate(const std::string& source) const {
  for (int a = 0; a < 3; ++a) {
    if (size[a] <= 0)
      throw InputError(
          fmt::format("{}: size must be positive on every axis, got {} x {} x {}", source, size[0], size[1], size[2]));
    if (!(spacing[a] > 0.0) || !std::isfinite(spacing[a]))
      throw InputError(fmt::format("{}: spacing must be positive and finite, got ({}, {}, {})", source, spacing[0],
                                   spacing[1], spacing[2]));
  }
  if (size[0] > (std::int64_t{1} << 40) / size[1] / size[2])
    throw InputError(fmt::format("{}: {} x {} x {} voxels is too large", source, size[0], size[1], size[2]));
  if (!origin.allFinite() || !direction.allFinite())
    throw InputError(fmt::format("{}: origin and direction must be finite", source));
  const double det = direction.determinant();
  if (!(std::abs(det) > 1e-6))
    throw InputError(fmt::format("{}: direction matrix is singular (determinant {})", source, det));
}

Volume::Volume(VolumeGeometry geometry, VoxelBuffer voxels, const std::string& source)
    : m_geometry(std::move(geometry)), m_voxels(std::move(voxels)) {
  m_geometry.validate(source);
  const std::size_t count = std::visit([](const auto& v) { return v.size(); }, m_voxels);
  if (count != static_cast<std::size_t>(m_geometry.num_voxels()))
    throw InputError(fmt::format("{}: expected {} voxels ({} x {} x {}) but got {}", source, m_geometry.num_voxels(),
                                 m_geometry.size[0], m_geometry.size[1], m_geometry.size[2], count));
}

Volume::Volume(VolumeGeometry geometry, VoxelSpan voxels, std::shared_ptr<const void> owner, const std::string& source)
    : m_geometry(std::move(geometry)), m_borrowed(voxels), m_owner(std::move(owner)) {
  if (!m_owner) throw std::logic_error("Volume: borrowed voxels need an owner that keeps them alive");
  m_geometry.validate(source);
  const std::size_t count = std::visit([](const auto& v) { return v.size(); }, m_borrowed);
  if (count != static_cast<std::size_t>(m_geometry.num_voxels()))
    throw InputError(fmt::format("{}: expected {} voxels ({} x {} x {}) but got {}", source, m_geometry.num_voxels(),
                                 m_geometry.size[0], m_geometry.size[1], m_geometry.size[2], count));
}

VoxelSpan Volume::voxel_data() const {
  if (m_owner) return m_borrowed;
  return std::visit([](const auto& v) -> VoxelSpan { return std::span(v.data(), v.size()); }, m_voxels);
}

const VoxelBuffer& Volume::voxels() const {
  if (m_owner) throw std::logic_error("Volume::voxels: the volume borrows its voxels; read voxel_data()");
  return m_voxels;
}

float Volume::value(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const std::size_t at = static_cast<std::size_t>(i + m_geometry.size[0] * (j + m_geometry.size[1] * k));
  const auto at_index = [at](const auto& v) { return static_cast<float>(v[at]); };
  return m_owner ? std::visit(at_index, m_borrowed) : std::visit(at_index, m_voxels);
}

float Volume::nearest_value(const Vec3& x) const {
  const Vec3 q = m_geometry.index_from_world(x);
  std::int64_t index[3];
  for (int a = 0; a < 3; ++a) index[a] = std::clamp<std::int64_t>(std::llround(q[a]), 0, m_geometry.size[a] - 1);
  return value(index[0], index[1], index[2]);
}

std::pair<float, float> Volume::value_range() const {
  return std::visit(
      [](const auto& v) -> std::pair<float, float> {
        if (v.empty()) return {0.0f, 0.0f};
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        return {static_cast<float>(*lo), static_cast<float>(*hi)};
      },
      voxel_data());
}

}  // namespace warpslice
