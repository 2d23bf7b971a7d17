#pragma once
// MetaImage (.mha with the data inline, .mhd with a separate raw file), ITK's LPS convention:
// world = Offset + TransformMatrix * diag(ElementSpacing) * index, TransformMatrix listing the
// direction of index axis 0, then axis 1, then axis 2.
#include <filesystem>

#include "warpslice/core/image_plane.hpp"
#include "warpslice/core/volume.hpp"

namespace warpslice {

/// Reads MET_UCHAR, MET_SHORT, MET_USHORT and MET_FLOAT volumes (2-D or 3-D, one channel, either
/// byte order, raw or zlib-compressed). Throws InputError naming the file for anything else.
Volume read_metaimage(const std::filesystem::path& path);

/// Writes the volume exactly (its voxel type, geometry, uncompressed unless `compress`).
void write_metaimage(const std::filesystem::path& path, const Volume& volume, bool compress = false);

/// Element types a slice image can be written with.
enum class MetaElementType { UInt8, Int16, UInt16, Int32, Float32, Float64 };

/// Writes a W x H image (with `channels` values per pixel, row-major) placed in 3-D by `plane`:
/// axes u, v and the normal, so that it overlays the volume in ITK-based viewers.
void write_metaimage_plane(const std::filesystem::path& path, const ImagePlane& plane, MetaElementType type,
                           int channels, const void* data);

}  // namespace warpslice
