#pragma once
// A synthetic ultrasound reference volume by the convolution speckle model: random complex
// scatterers weighted by tissue echogenicity, convolved with a Gaussian point-spread function
// (separable, per voxel axis) and envelope-detected. The envelope is the volume to deform and
// slice; an 8-bit B-mode volume is that envelope through a display chain.
#include <cstdint>
#include <functional>

#include "warpslice/core/volume.hpp"
#include "warpslice/modalities/display_chain.hpp"

namespace warpslice {

struct SpeckleVolumeOptions {
  VolumeGeometry geometry;
  /// Relative backscatter amplitude at a point (mm); 1 for the background tissue.
  std::function<double(const Vec3&)> echogenicity = [](const Vec3&) { return 1.0; };
  /// Standard deviation of the point-spread function along each voxel axis (mm).
  Vec3 psf_sigma{0.35, 0.8, 0.2};
  /// Fraction of voxels that hold a scatterer, in (0, 1] (1: fully developed speckle; fewer
  /// scatterers give the brighter, sparser speckle of e.g. fat or blood). Amplitudes are scaled
  /// by 1/sqrt(density), so the mean backscattered power follows the echogenicity alone.
  std::function<double(const Vec3&)> scatterer_density = [](const Vec3&) { return 1.0; };
  std::uint64_t seed = 20090101;
  /// Called with a fraction in [0, 1] as the work advances (the library itself never prints).
  std::function<void(double)> progress;
};

/// The envelope as a float32 volume, scaled so that its median over the volume is 1 (0 dB), as a
/// scanner's gain would place it. Throws InputError for an invalid geometry, a non-positive PSF
/// width, or a density outside (0, 1] or echogenicity below 0 at some voxel (named).
Volume make_speckle_envelope(const SpeckleVolumeOptions& options);

/// The display chain of the 8-bit speckle volume: 50 dB dynamic range, the median envelope at
/// grey level 0.45 of it (gain -27.5 dB).
DisplayChain speckle_volume_display();

/// make_speckle_envelope through `display` (TGC evaluated at depth 0: a volume has no beam), as
/// a uint8 volume.
Volume make_speckle_volume(const SpeckleVolumeOptions& options, const DisplayChain& display = speckle_volume_display());

}  // namespace warpslice
