#pragma once
// Private: the linear sub-tets whose edges carry the mass-spring model's springs, per element
// type (local node indices, VTK order). Van Gelder's volume-weighted rule is defined for
// simplices, so every element is split into tets and each spring gets w E V / L0^2 from every
// sub-tet it bounds.
#include <array>

#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/pyr5.hpp"
#include "warpslice/elements/tet10.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/elements/wedge6.hpp"

namespace warpslice::models_detail {

template <class Element>
struct SpringCells;

template <>
struct SpringCells<Tet4> {
  static constexpr double kWeight = 1.0;
  static constexpr std::array<std::array<int, 4>, 1> kTets{{{0, 1, 2, 3}}};
};

/// The standard split into eight: a tet at each corner (the corner and its three mid-edge
/// nodes) and the inner octahedron cut along the diagonal between the midpoints of edges (0,1)
/// and (2,3). Springs join corners to mid-edge nodes and mid-edge nodes to each other, so the
/// network resolves the quadratic element's nodes.
template <>
struct SpringCells<Tet10> {
  static constexpr double kWeight = 1.0;
  static constexpr std::array<std::array<int, 4>, 8> kTets{
      {{0, 4, 6, 7}, {1, 4, 5, 8}, {2, 5, 6, 9}, {3, 7, 8, 9}, {4, 9, 5, 6}, {4, 9, 6, 7}, {4, 9, 7, 8}, {4, 9, 8, 5}}};
};

/// Springs on the 12 edges alone would leave a hexahedron free to shear. Both five-tet splits
/// (one around the tet of corners 0, 2, 5, 7, the other around 1, 3, 4, 6), each at half weight:
/// together they put a spring on every edge and both diagonals of every face, symmetric under
/// the cube's symmetries, and cover the hexahedron's volume once.
template <>
struct SpringCells<Hex8> {
  static constexpr double kWeight = 0.5;
  static constexpr std::array<std::array<int, 4>, 10> kTets{{{0, 2, 5, 7},
                                                             {1, 0, 2, 5},
                                                             {3, 0, 2, 7},
                                                             {4, 0, 5, 7},
                                                             {6, 2, 5, 7},
                                                             {1, 3, 4, 6},
                                                             {0, 1, 3, 4},
                                                             {2, 1, 3, 6},
                                                             {5, 1, 4, 6},
                                                             {7, 3, 4, 6}}};
};

/// The two three-tet splits whose diagonals differ on every quadrilateral face (0-3-4-1, 1-4-5-2,
/// 2-5-3-0), each at half weight: a spring on both diagonals of each, symmetric under swapping the
/// triangles, and the volume covered once.
template <>
struct SpringCells<Wedge6> {
  static constexpr double kWeight = 0.5;
  static constexpr std::array<std::array<int, 4>, 6> kTets{
      {{0, 1, 2, 3}, {1, 2, 3, 4}, {2, 3, 4, 5}, {3, 4, 5, 0}, {4, 5, 0, 1}, {5, 0, 1, 2}}};
};

/// Both two-tet splits of the base (along 0-2 and along 1-3), each at half weight.
template <>
struct SpringCells<Pyr5> {
  static constexpr double kWeight = 0.5;
  static constexpr std::array<std::array<int, 4>, 4> kTets{{{0, 1, 2, 4}, {0, 2, 3, 4}, {1, 2, 3, 4}, {1, 3, 0, 4}}};
};

}  // namespace warpslice::models_detail
