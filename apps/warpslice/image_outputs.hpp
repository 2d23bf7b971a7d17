#pragma once
// Writing a SliceImage's layers, shared by the slice and demo commands.
#include <filesystem>

#include "warpslice/core/slicer.hpp"
#include "warpslice/core/volume.hpp"
#include "warpslice/io/image_file.hpp"
#include "warpslice/io/metaimage.hpp"

namespace warpslice::cli {

/// PNG window for a volume: 0..255 for 8-bit volumes, the voxel value range otherwise.
inline DisplayWindow display_window(const Volume& volume) {
  if (volume.type() == VoxelType::UInt8) return {0.0f, 255.0f};
  const auto [lo, hi] = volume.value_range();
  return {lo, hi > lo ? hi : lo + 1.0f};
}

inline void write_element_ids(const std::filesystem::path& path, const SliceImage& image) {
  write_metaimage_plane(path, image.plane, MetaElementType::Int32, 1, image.element_ids.data());
}

inline void write_rest_points(const std::filesystem::path& path, const SliceImage& image) {
  write_metaimage_plane(path, image.plane, MetaElementType::Float64, 3, image.rest_points.data());
}

}  // namespace warpslice::cli
