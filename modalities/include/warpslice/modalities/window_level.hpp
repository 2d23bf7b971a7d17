#pragma once
// CT and MR display: window/level onto 8 bits. Float outputs keep physical values (HU, MR
// intensity); only the 8-bit display is windowed.
#include <string>
#include <vector>

#include "warpslice/core/volume.hpp"
#include "warpslice/io/image_file.hpp"

namespace warpslice {

/// Values level - window/2 .. level + window/2 map linearly onto black .. white, clamped outside.
/// (DICOM's VOI LUT function, PS3.3 C.11.2.1.2, centres its ramp half a unit lower and spans
/// window - 1; the difference is under half a grey level for the presets below.)
struct WindowLevel {
  double window = 400.0;
  double level = 40.0;

  /// Throws InputError unless both are finite and window > 0.
  void validate(const std::string& source) const;
  DisplayWindow display() const;
};

/// The CT presets that OHIF ships: "ct-brain" W80/L40, "ct-soft-tissue" W400/L40, "ct-lung"
/// W1500/L-600, "ct-bone" W2500/L480. InputError for another name.
WindowLevel ct_window_preset(const std::string& name);
std::vector<std::string> ct_window_preset_names();

/// The window from the `low_percent` to the `high_percent` percentile of the volume's voxels (MR
/// has no absolute scale: 1-99 % is the usual default). Computed over the whole volume, so that
/// every frame of a sequence is shown with the same window.
WindowLevel percentile_window(const Volume& volume, double low_percent = 1.0, double high_percent = 99.0);

}  // namespace warpslice
