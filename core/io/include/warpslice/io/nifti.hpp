#pragma once
// NIfTI-1 and NIfTI-2 volumes (.nii, .nii.gz, .hdr/.img) through nifti2_io.
#include <filesystem>

#include "warpslice/core/volume.hpp"

namespace warpslice {

/// Reads a 3-D (or 2-D) single-component volume. The frame is the sform if its code is set,
/// else the qform, else the voxel sizes alone; NIfTI's RAS+ coordinates are converted to the
/// LPS frame that MetaImage and ITK use (x and y negated), so one scan stored in either format
/// lands in the same place. uint8, int16, uint16 and float32 voxels are kept; other types, and
/// any voxels with a scaling slope, become float32 (slope and intercept applied).
Volume read_nifti(const std::filesystem::path& path);

}  // namespace warpslice
