#pragma once
// Where an ultrasound probe's face is and which way it looks. One pose serves both the contact
// model (the face presses the tissue) and the imaging geometry (the face images it).
#include <string>

#include "warpslice/core/types.hpp"

namespace warpslice {

struct ProbePose {
  Vec3 centre{0, 0, 0};   ///< centre of the face (mm)
  Vec3 axis{0, 0, -1};    ///< beam direction, into the tissue
  Vec3 lateral{1, 0, 0};  ///< along the transducer array: the image's columns

  /// Throws InputError (naming `source`) unless all values are finite and axis and lateral are
  /// orthonormal to 1e-6: a pose is used as given, never silently normalized.
  void validate(const std::string& source) const;
  /// axis x lateral: the elevational direction, the image plane's normal up to sign.
  Vec3 elevation() const { return axis.cross(lateral); }
};

}  // namespace warpslice
