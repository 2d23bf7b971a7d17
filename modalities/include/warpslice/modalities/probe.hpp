#pragma once
// Ultrasound probes as values: a shape (linear, curvilinear, phased), an imaging depth, a pixel
// spacing and a pose. A probe gives the image plane (columns along its lateral direction, rows
// along depth, the field of view's bounding rectangle), the field of view as exact per-row pixel
// spans for the slicer, and the face that presses the tissue in the contact model.
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "warpslice/core/image_plane.hpp"
#include "warpslice/core/pixel_mask.hpp"
#include "warpslice/core/probe_pose.hpp"
#include "warpslice/models/probe_contact.hpp"

namespace warpslice {

/// A flat array of `width_mm`; the field of view is the rectangle |lateral| <= W/2, 0 <= depth <= D.
struct LinearProbe {
  double width_mm = 38.0;
};

/// A convex array of radius `radius_mm` spanning `fov_deg`. The apex is centre - R * axis; a point
/// at distance r from it and at angle a from the axis is inside iff R <= r <= R + D, |a| <= fov/2.
struct CurvilinearProbe {
  double radius_mm = 49.6;
  double fov_deg = 75.0;
};

/// A small flat array of `aperture_mm` steering a sector of `fov_deg` from the face centre (the
/// apex): inside iff 0 <= r <= D and |a| <= fov/2.
struct PhasedProbe {
  double fov_deg = 90.0;
  double aperture_mm = 20.0;
};

enum class ProbeType { Linear, Curvilinear, Phased };
/// "linear", "curvilinear" or "phased".
const char* probe_type_name(ProbeType type);

struct Probe {
  std::variant<LinearProbe, CurvilinearProbe, PhasedProbe> shape = LinearProbe{};
  double depth_mm = 60.0;      ///< imaging depth below the face (mm)
  double spacing_mm = 0.2;     ///< square pixels (mm)
  double elevation_mm = 10.0;  ///< the face's extent across the array, for contact (mm)
  ProbePose pose;              ///< where the face is now (pressed in or not) and where it looks

  /// A pixel centre within this distance (mm) outside the field of view's closed boundary counts
  /// as inside, so that pixels exactly on its edges (the row at depth D, the fan's side rays)
  /// are inside whatever the rounding of their coordinates.
  static constexpr double kEdgeTolerance = 1e-9;

  ProbeType type() const { return static_cast<ProbeType>(shape.index()); }
  /// Throws InputError (naming `source`) for a pose that is not orthonormal, non-positive or
  /// non-finite sizes, a field of view outside (0, 180) degrees, or an image over
  /// ImagePlane::kMaxPixels.
  void validate(const std::string& source) const;

  /// The membership test of the field of view, at `lateral` mm from the axis and `depth` mm
  /// below the face centre along the axis (negative: behind the face).
  bool in_field_of_view(double lateral, double depth) const;

  /// Columns and rows of the image and where pixel (0, 0) sits: pixel (i, j) is at lateral
  /// (i - centre_column) * spacing and depth (j + first_row) * spacing. The axis runs through the
  /// centre of column centre_column; the face centre is on a row when first_row <= 0.
  struct Grid {
    std::int64_t width = 0, height = 0;
    std::int64_t centre_column = 0;
    std::int64_t first_row = 0;
  };
  Grid grid() const;
  /// Lateral offset and depth (mm) of pixel (i, j)'s centre.
  Vec2 pixel_position(std::int64_t i, std::int64_t j) const;
  /// The image plane: u = lateral, v = axis, the field of view's bounding rectangle.
  ImagePlane image_plane() const;
  /// The field of view's pixels: in_field_of_view at every pixel centre, as row spans.
  PixelMask field_of_view() const;

  /// Half the face's extent along the array: W/2, R sin(fov/2) or aperture/2 (mm).
  double face_half_length() const;
  /// The face as a contact for the models: the same pose pressed `indentation` mm along the axis
  /// from where it first touched the surface (flat, or convex with the probe's radius).
  ProbeFace contact_face(double indentation) const;
};

/// A probe type with typical sizes (see docs/modalities.md for their sources), posed at the origin
/// looking along -z: "linear-38" (38 mm x 60 mm), "convex-c5-2" (R 49.6 mm, 75 degrees, 120 mm),
/// "convex-60" (R 60 mm, 56 degrees, 120 mm), "phased-p4-2" (90 degrees, 110 mm).
Probe probe_preset(const std::string& name);
/// The preset names, in the order above.
std::vector<std::string> probe_preset_names();

}  // namespace warpslice
