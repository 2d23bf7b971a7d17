#include "warpslice/core/sampling.hpp"

namespace warpslice {

const char* interpolation_name(Interpolation interpolation) {
  return interpolation == Interpolation::Nearest ? "nearest" : "linear";
}

}  // namespace warpslice
