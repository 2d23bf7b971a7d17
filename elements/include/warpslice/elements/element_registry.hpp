#pragma once
// The one registry of element types. Every type is a stateless struct with the same traits
// (FiniteElement says which); ElementTypes lists them in the order of the ElementType enum; and
// visit_element is the one switch from a run-time ElementType to the compile-time type. A type
// left out of the list, listed out of order, or missing a trait is a compile error here, not an
// empty table at run time.
//
// Adding a type: one header with its traits (as tet4.hpp), its enumerator in element_type.hpp,
// and its entry in ElementTypes below. The mesh, the file readers and writers, the models and the
// slicer dispatch through visit_element.
#include <array>
#include <concepts>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include <Eigen/Dense>

#include "warpslice/elements/element_type.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/pyr5.hpp"
#include "warpslice/elements/tet10.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/elements/wedge6.hpp"

namespace warpslice {

/// What every element type says of itself.
template <class E>
concept FiniteElement = std::is_empty_v<E> && std::default_initializable<E> && requires(const Eigen::Vector3d& xi) {
  { E::kType } -> std::convertible_to<ElementType>;
  { E::kName } -> std::convertible_to<const char*>;    // "hexahedron"
  { E::kPlural } -> std::convertible_to<const char*>;  // "hexahedra"
  { E::kVtkCellType } -> std::convertible_to<int>;
  { E::kNumNodes } -> std::convertible_to<int>;
  { E::kNumCorners } -> std::convertible_to<int>;
  { E::kNumEdges } -> std::convertible_to<int>;
  { E::kNumFaces } -> std::convertible_to<int>;
  { E::kMaxFaceCorners } -> std::convertible_to<int>;  // corners of the largest face
  { E::kPixelMapping } -> std::convertible_to<PixelMapping>;
  { E::kMultilinear } -> std::convertible_to<bool>;    // sub-boxes bracket the map by their corners
  { E::kAffine } -> std::convertible_to<bool>;         // the inverse map is one solve
  { E::kReferenceCube } -> std::convertible_to<bool>;  // reference cell [0, 1]^3 (else the unit tet)
  E::kCorners;                                         // reference coordinates of each corner
  E::kEdges;                                           // corner pairs
  E::kFaces;                  // corners of each face, outward normal for a positive element (-1 pads short faces)
  E::kFaceSizes;              // corners of each face
  E::kFaceEdges;              // edges around each face
  E::kMirror;                 // node permutation that reverses the orientation
  typename E::CornerElement;  // the straight element of its corners, which the slicer cuts
  {E::shape_functions(xi)};
  {E::shape_gradients(xi)};
  { E::contains(xi, 0.0) } -> std::convertible_to<bool>;
  { E::exit_face(xi, 0.0) } -> std::convertible_to<int>;
  { E::centroid() } -> std::convertible_to<Eigen::Vector3d>;
  {E::quadrature()};
};

template <class... Elements>
struct ElementList {
  static constexpr std::size_t size = sizeof...(Elements);
};

/// Every element type, in the order of ElementType.
using ElementTypes = ElementList<Tet4, Tet10, Hex8, Wedge6, Pyr5>;

namespace element_registry_detail {

template <class... Elements>
constexpr bool listed_in_enum_order(ElementList<Elements...>) {
  std::size_t index = 0;
  return ((static_cast<std::size_t>(Elements::kType) == index++) && ...);
}

template <class... Elements>
constexpr bool all_finite_elements(ElementList<Elements...>) {
  return (FiniteElement<Elements> && ...);
}

template <class E>
constexpr bool is_permutation(const std::array<int, E::kNumNodes>& p) {
  std::array<bool, E::kNumNodes> seen{};
  for (int k : p) {
    if (k < 0 || k >= E::kNumNodes || seen[static_cast<std::size_t>(k)]) return false;
    seen[static_cast<std::size_t>(k)] = true;
  }
  return true;
}

template <class... Elements>
constexpr bool mirrors_are_permutations(ElementList<Elements...>) {
  return (is_permutation<Elements>(Elements::kMirror) && ...);
}

// Edge k of face f joins its corners k and k + 1, and the padding is -1.
template <class E>
constexpr bool faces_follow_their_edges() {
  for (int f = 0; f < E::kNumFaces; ++f) {
    const int size = E::kFaceSizes[f];
    if (size < 3 || size > E::kMaxFaceCorners) return false;
    for (int k = 0; k < E::kMaxFaceCorners; ++k) {
      if (k >= size) {
        if (E::kFaces[f][k] != -1 || E::kFaceEdges[f][k] != -1) return false;
        continue;
      }
      const int a = E::kFaces[f][k], b = E::kFaces[f][(k + 1) % size];
      const auto& edge = E::kEdges[E::kFaceEdges[f][k]];
      if (!((edge[0] == a && edge[1] == b) || (edge[0] == b && edge[1] == a))) return false;
    }
  }
  return true;
}

template <class... Elements>
constexpr bool all_faces_follow_their_edges(ElementList<Elements...>) {
  return (faces_follow_their_edges<Elements>() && ...);
}

}  // namespace element_registry_detail

static_assert(element_registry_detail::all_finite_elements(ElementTypes{}), "every listed type has every trait");
static_assert(ElementTypes::size == static_cast<std::size_t>(ElementType::Count),
              "every ElementType has its entry in ElementTypes");
static_assert(element_registry_detail::listed_in_enum_order(ElementTypes{}),
              "ElementTypes lists the types in the order of ElementType");
static_assert(element_registry_detail::mirrors_are_permutations(ElementTypes{}), "kMirror permutes the nodes");
static_assert(element_registry_detail::all_faces_follow_their_edges(ElementTypes{}),
              "kFaceEdges[f][k] joins corners k and k + 1 of kFaces[f]");

namespace element_registry_detail {

template <class Visitor, class... Elements>
auto visit(ElementType type, Visitor&& visitor, ElementList<Elements...>) {
  using Result = std::common_type_t<decltype(visitor(Elements{}))...>;
  if constexpr (std::is_void_v<Result>) {
    const bool visited = ((type == Elements::kType ? (visitor(Elements{}), true) : false) || ...);
    if (!visited) throw std::logic_error("visit_element: not an element type");
  } else {
    std::optional<Result> result;  // the result may be move-only (a model) and have no default
    const bool visited = ((type == Elements::kType ? (result.emplace(visitor(Elements{})), true) : false) || ...);
    if (!visited) throw std::logic_error("visit_element: not an element type");
    return Result(std::move(*result));
  }
}

}  // namespace element_registry_detail

/// Calls visitor(E{}) for the element type E named by `type` and returns what it returns (by value).
template <class Visitor>
auto visit_element(ElementType type, Visitor&& visitor) {
  return element_registry_detail::visit(type, std::forward<Visitor>(visitor), ElementTypes{});
}

/// Calls visitor(E{}) for every element type, in list order.
template <class Visitor>
void for_each_element_type(Visitor&& visitor) {
  [&]<class... Elements>(ElementList<Elements...>) { (visitor(Elements{}), ...); }(ElementTypes{});
}

}  // namespace warpslice
