#include "warpslice/core/sampling.hpp"

namespace warpslice {

const char* interpolation_name(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::Nearest: return "nearest";
    case Interpolation::Linear: return "linear";
    case Interpolation::Cubic: return "cubic";
  }
  return "?";
}

}  // namespace warpslice
