#pragma once
#include <filesystem>

#include "warpslice/core/volume.hpp"

namespace warpslice {

/// Reads a volume by its extension (.mha, .mhd, .nii, .nii.gz, .hdr), or, when `path` is a folder,
/// the DICOM series in it (see read_dicom_series).
Volume read_volume(const std::filesystem::path& path);

}  // namespace warpslice
