#pragma once
// A synthetic B-mode reference volume by the convolution speckle model: random complex
// scatterers weighted by tissue echogenicity, convolved with a Gaussian point-spread function
// (separable, per voxel axis), envelope-detected and log-compressed to 8 bits.
#include <cstdint>
#include <functional>

#include "warpslice/core/volume.hpp"

namespace warpslice {

struct SpeckleVolumeOptions {
  VolumeGeometry geometry;
  /// Relative backscatter amplitude at a point (mm); 1 for the background tissue.
  std::function<double(const Vec3&)> echogenicity = [](const Vec3&) { return 1.0; };
  /// Standard deviation of the point-spread function along each voxel axis (mm).
  Vec3 psf_sigma{0.35, 0.8, 0.2};
  double dynamic_range_db = 50.0;  ///< envelope range mapped onto 0..255
  double median_grey = 0.45;       ///< where the median envelope lands in 0..1 of that range
  std::uint64_t seed = 20090101;
  /// Called with a fraction in [0, 1] as the work advances (the library itself never prints).
  std::function<void(double)> progress;
};

/// Throws InputError for an invalid geometry or a non-positive PSF width.
Volume make_speckle_volume(const SpeckleVolumeOptions& options);

}  // namespace warpslice
