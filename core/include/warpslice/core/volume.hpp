#pragma once
// A reference volume I0: a regular voxel grid in a physical frame (mm).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "warpslice/core/types.hpp"

namespace warpslice {

enum class VoxelType { UInt8, Int16, UInt16, Float32 };

/// Name of a voxel type as users write it ("uint8", "int16", "uint16", "float32").
const char* voxel_type_name(VoxelType type);

/// Voxels of one of the supported types, x fastest, then y, then z.
using VoxelBuffer =
    std::variant<std::vector<std::uint8_t>, std::vector<std::int16_t>, std::vector<std::uint16_t>, std::vector<float>>;
/// The same voxels wherever they live: a volume's own buffer, or memory it borrows.
using VoxelSpan = std::variant<std::span<const std::uint8_t>, std::span<const std::int16_t>,
                               std::span<const std::uint16_t>, std::span<const float>>;

/// Geometry of a voxel grid: world = origin + direction * diag(spacing) * index, with the centre
/// of voxel (0,0,0) at the origin. direction holds unit axis vectors as columns.
struct VolumeGeometry {
  Index3 size{0, 0, 0};
  Vec3 spacing{1, 1, 1};
  Vec3 origin{0, 0, 0};
  Mat3 direction = Mat3::Identity();

  /// Throws InputError (naming `source`) unless sizes are positive, spacing positive and finite,
  /// and direction invertible.
  void validate(const std::string& source) const;
  Mat3 world_from_index_linear() const { return direction * spacing.asDiagonal(); }
  Mat3 index_from_world_linear() const { return world_from_index_linear().inverse(); }
  Vec3 world_from_index(const Vec3& index) const { return origin + world_from_index_linear() * index; }
  Vec3 index_from_world(const Vec3& world) const { return index_from_world_linear() * (world - origin); }
  std::int64_t num_voxels() const { return size[0] * size[1] * size[2]; }
};

class Volume {
 public:
  Volume() = default;
  /// Takes ownership of voxels; throws InputError if their count does not match geometry.size.
  Volume(VolumeGeometry geometry, VoxelBuffer voxels, const std::string& source = "volume");
  /// Borrows voxels that `owner` keeps alive (a numpy array's, for one): no copy. Copies of the
  /// volume share them. They must not change while the volume is sampled.
  Volume(VolumeGeometry geometry, VoxelSpan voxels, std::shared_ptr<const void> owner,
         const std::string& source = "volume");

  const VolumeGeometry& geometry() const { return m_geometry; }
  /// The voxels, owned or borrowed: what samplers and writers read.
  VoxelSpan voxel_data() const;
  /// The volume's own buffer; std::logic_error for a volume that borrows its voxels.
  const VoxelBuffer& voxels() const;
  bool borrows_voxels() const { return m_owner != nullptr; }
  VoxelType type() const { return static_cast<VoxelType>(m_owner ? m_borrowed.index() : m_voxels.index()); }

  /// Voxel value as float; index must be inside the grid.
  float value(std::int64_t i, std::int64_t j, std::int64_t k) const;
  /// The value of the voxel nearest the world point `x` (mm), clamped to the grid: what a label
  /// volume holds there.
  float nearest_value(const Vec3& x) const;
  /// Smallest and largest voxel value.
  std::pair<float, float> value_range() const;

 private:
  VolumeGeometry m_geometry;
  VoxelBuffer m_voxels;
  VoxelSpan m_borrowed;                 // with m_owner: the borrowed voxels
  std::shared_ptr<const void> m_owner;  // null: the voxels are m_voxels
};

}  // namespace warpslice
