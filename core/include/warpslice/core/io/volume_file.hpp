#pragma once
#include <filesystem>

#include "warpslice/core/volume.hpp"

namespace warpslice {

/// Reads a volume by its extension: .mha, .mhd, .nii, .nii.gz, .hdr.
Volume read_volume(const std::filesystem::path& path);

}  // namespace warpslice
