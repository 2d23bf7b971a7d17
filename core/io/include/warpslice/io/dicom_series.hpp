#pragma once
// A DICOM image series (one file per slice, e.g. a CT or MR export) read as one volume, in LPS as
// DICOM's patient frame defines it.
#include <filesystem>

#include "warpslice/core/volume.hpp"

namespace warpslice {

/// Reads every file directly in `folder` (not its subfolders) as the slices of one series.
///
/// Files that are not DICOM at all (no "DICM" after a 128-byte preamble: a README, hidden files)
/// and DICOMDIR are skipped; every other file must be a single-frame grey-scale image of the same
/// series (SeriesInstanceUID, ImageOrientationPatient within 1e-4, Rows, Columns, PixelSpacing,
/// bits and pixel representation), or the whole read is refused. Reads take turns (GDCM's message
/// switches are process-wide and are turned off while reading).
///
/// Geometry: index i runs along a row (ImageOrientationPatient's row cosine, spacing
/// PixelSpacing[1]), j down the columns (column cosine, PixelSpacing[0]), k along the slice
/// normal row x column, the slices sorted by ImagePositionPatient projected on it. The origin is
/// the first sorted slice's ImagePositionPatient and the slice spacing the mean gap (first to last
/// over n-1). Slice gaps may vary by rounding: each gap must lie within 5 % of the mean, and each
/// slice within a tenth of the mean gap of where the regular grid puts it, so the largest position
/// error is 0.1 mean gaps (a voxel is never placed further than that from its slice's recorded
/// position). A gap outside that (a missing slice, a multi-segment scan) is refused, naming the
/// slices around it, and so is a stack whose positions leave the normal's line by more than a
/// tenth of the smaller pixel spacing (gantry tilt is not supported). A series of one slice takes
/// its third spacing from SpacingBetweenSlices or else SliceThickness.
///
/// Values: RescaleSlope and RescaleIntercept are applied (CT in HU); the result is int16 when
/// every rescaled value is an integer that fits int16, else float32. Without rescaling, uint8,
/// int16 and uint16 pixels keep their type and other stored types become float32.
///
/// Throws InputError naming the folder (and the file where one is to blame) for anything else:
/// no DICOM files, a mixed series, two slices at one position, an undecodable transfer syntax,
/// multi-frame files, missing position or orientation, bad spacing, a truncated file, or a series
/// over 2^31 voxels.
Volume read_dicom_series(const std::filesystem::path& folder);

}  // namespace warpslice
