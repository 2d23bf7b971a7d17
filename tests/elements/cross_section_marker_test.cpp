#include "warpslice/elements/cross_section_marker.hpp"

#include <set>

#include <gtest/gtest.h>

#include "warpslice/elements/tet4.hpp"

namespace warpslice {
namespace {

// Every sign pattern gives the cut edges as one closed cycle in which consecutive edges share a face.
TEST(CrossSectionMarker, Tet4CyclesAreClosedFaceWalks) {
  using Marker = CrossSectionMarker<Tet4>;
  for (unsigned above = 0; above < 16; ++above) {
    const auto& cycle = Marker::cycle(above);
    const int corners_above = __builtin_popcount(above);
    const int expected = (corners_above == 0 || corners_above == 4) ? 0 : (corners_above == 2 ? 4 : 3);
    ASSERT_EQ(cycle.size, expected) << "pattern " << above;
    std::set<int> seen;
    for (int c = 0; c < cycle.size; ++c) {
      const int e = cycle.edges[c];
      const int next = cycle.edges[(c + 1) % cycle.size];
      const auto& ends = Tet4::kEdges[e];
      EXPECT_NE((above >> ends[0]) & 1u, (above >> ends[1]) & 1u) << "edge " << e << " is not cut";
      seen.insert(e);
      bool share_face = false;
      for (const auto& face : Tet4::kFaceEdges) {
        bool has_e = false, has_next = false;
        for (int fe : face) has_e |= fe == e, has_next |= fe == next;
        share_face |= has_e && has_next;
      }
      EXPECT_TRUE(share_face) << "pattern " << above << ": edges " << e << " and " << next;
    }
    EXPECT_EQ(static_cast<int>(seen.size()), cycle.size);
  }
}

}  // namespace
}  // namespace warpslice
