#pragma once
// The run-time names of the element types. Their compile-time traits, and the one switch from
// these names to them, are element_registry.hpp.
#include <cstdint>

namespace warpslice {

/// The element types a mesh can hold, in the order of ElementTypes (element_registry.hpp).
enum class ElementType : std::uint8_t {
  Tet4,
  Tet10,
  Hex8,
  Wedge6,
  Pyr5,
  Count  ///< not a type: how many there are
};

/// How the slicer maps a pixel of an element back to its rest position.
enum class PixelMapping : std::uint8_t {
  Affine,            ///< one affine map per cross-section (linear tets)
  AffineOrPerPixel,  ///< by the corner element's affine map, or per pixel when asked (10-node tets)
  PerPixel,          ///< Newton on the element's map at every pixel (hexahedra, wedges, pyramids)
};

}  // namespace warpslice
