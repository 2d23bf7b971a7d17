#pragma once
// The ultrasound beam's thickness across the image plane. A real array is focused in elevation
// by a lens: its beam is as wide as the face at the face, narrowest at the elevation focus, and
// diverges beyond, so structures just off the plane show where the beam is wide and vanish near
// the focus. The beam is modelled as a Gaussian beam of that waist, imaged as weighted sample
// planes across the plane (a weighted slab whose weights follow each pixel's depth).
#include <string>
#include <vector>

namespace warpslice {

struct ElevationalBeam {
  double aperture_mm = 10.0;     ///< width (FWHM) at the face: the probe's elevation
  double focus_depth_mm = 40.0;  ///< depth along the beam where it is narrowest
  double focal_width_mm = 2.0;   ///< its width (FWHM) there
  /// Sample planes across the widest part of the beam in the image, odd: 1 is a plain slice.
  int samples = 1;

  /// Throws InputError naming `source` unless the widths and focus depth are positive and finite,
  /// focal width <= aperture, and samples is odd in [1, 63].
  void validate(const std::string& source) const;
  /// FWHM at `depth_mm` along the beam: w_f sqrt(1 + ((z - z_f) / z_R)^2), with the Rayleigh
  /// length z_R set so that the width at the face is the aperture (a constant width when the
  /// aperture equals the focal width).
  double width_at(double depth_mm) const;
  /// Offsets (mm) of the sample planes along the plane's normal: `samples` equal steps across the
  /// widest beam over depths [0, max_depth_mm], centred on the plane.
  std::vector<double> offsets(double max_depth_mm) const;
  /// Relative weight of the sample at `offset_mm` for a pixel at `depth_mm`: the Gaussian profile
  /// of that depth's FWHM, exp(-4 ln 2 (offset / width)^2), and 0 below kNegligible (1 % of the
  /// centre's), so that a sample plane is sampled only where the beam reaches it. The central
  /// sample's weight is 1.
  double weight(double offset_mm, double depth_mm) const;
  static constexpr double kNegligible = 0.01;
};

}  // namespace warpslice
