// The element registry: visit_element reaches each type with its own traits, every type's mirror
// permutation reverses its orientation, and the run-time names match the types.
#include <memory>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "warpslice/core/mesh.hpp"
#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/element_registry.hpp"

namespace warpslice {
namespace {

using Vec3 = Eigen::Vector3d;

// The reference element's nodes: corners, then (10-node tets) the middle of each edge.
template <class Element>
ElementNodes<Element> reference_nodes() {
  ElementNodes<Element> x;
  for (int k = 0; k < Element::kNumCorners; ++k)
    x[k] = Vec3(Element::kCorners[k][0], Element::kCorners[k][1], Element::kCorners[k][2]);
  for (int k = Element::kNumCorners; k < Element::kNumNodes; ++k) {
    const auto& edge = Element::kEdges[k - Element::kNumCorners];
    x[k] = 0.5 * (x[edge[0]] + x[edge[1]]);
  }
  return x;
}

TEST(ElementRegistry, VisitReachesEachTypeWithItsOwnTraits) {
  std::set<std::string> names;
  int visited = 0;
  for_each_element_type([&](auto element) {
    using Element = decltype(element);
    ++visited;
    EXPECT_EQ(visit_element(Element::kType, [](auto e) { return decltype(e)::kNumNodes; }), Element::kNumNodes);
    EXPECT_STREQ(element_type_name(Element::kType), Element::kName);
    EXPECT_STREQ(element_type_plural(Element::kType), Element::kPlural);
    EXPECT_EQ(nodes_per_element(Element::kType), Element::kNumNodes);
    EXPECT_EQ(corners_per_element(Element::kType), Element::kNumCorners);
    EXPECT_EQ(faces_per_element(Element::kType), Element::kNumFaces);
    EXPECT_EQ(vtk_cell_type(Element::kType), Element::kVtkCellType);
    names.insert(Element::kName);
  });
  EXPECT_EQ(visited, static_cast<int>(ElementType::Count));
  EXPECT_EQ(names.size(), static_cast<std::size_t>(visited)) << "two types share a name";
}

TEST(ElementRegistry, VisitReturnsMoveOnlyResultsAndRefusesANonType) {
  const auto made = visit_element(ElementType::Hex8,
                                  [](auto element) { return std::make_unique<int>(decltype(element)::kNumFaces); });
  ASSERT_NE(made, nullptr);
  EXPECT_EQ(*made, 6);
  EXPECT_THROW(visit_element(ElementType::Count, [](auto) {}), std::logic_error);
}

TEST(ElementRegistry, EveryMirrorReversesTheOrientationAndKeepsTheElementWhole) {
  for_each_element_type([&](auto element) {
    using Element = decltype(element);
    const ElementNodes<Element> x = reference_nodes<Element>();
    ElementNodes<Element> mirrored;
    for (int k = 0; k < Element::kNumNodes; ++k) mirrored[k] = x[Element::kMirror[k]];
    for (const QuadraturePoint& q : Element::quadrature()) {
      EXPECT_GT(map_jacobian<Element>(x, q.xi).determinant(), 0.0) << Element::kName;
      EXPECT_LT(map_jacobian<Element>(mirrored, q.xi).determinant(), 0.0) << Element::kName << " mirrored";
    }
    // The mirrored element is the same set of points: its mid-edge nodes stay on their edges.
    for (int k = Element::kNumCorners; k < Element::kNumNodes; ++k) {
      const auto& edge = Element::kEdges[k - Element::kNumCorners];
      EXPECT_LT((mirrored[k] - 0.5 * (mirrored[edge[0]] + mirrored[edge[1]])).norm(), 1e-15) << Element::kName;
    }
  });
}

}  // namespace
}  // namespace warpslice
