#pragma once
// The generic convex-element cross-section marker. An element type supplies its corners, edges
// (kEdges) and faces as edge cycles (kFaceEdges); from those alone this builds, for every pattern
// of corners above and below the plane, the cut edges in the cyclic order of the cross-section
// polygon. Nothing here switches on the element type.
#include <array>
#include <cstdint>

namespace warpslice {

template <class Element>
class CrossSectionMarker {
 public:
  static constexpr int kNumPatterns = 1 << Element::kNumCorners;
  static constexpr int kMaxCutEdges = Element::kNumFaces;  // one polygon edge per face at most

  struct Cycle {
    std::int8_t size = 0;
    std::array<std::int8_t, kMaxCutEdges> edges{};
  };

  /// Cut edges, in polygon order, for `above` (bit k set: corner k lies on or above the plane).
  static const Cycle& cycle(unsigned above) { return table()[above]; }

 private:
  static const std::array<Cycle, kNumPatterns>& table() {
    static const std::array<Cycle, kNumPatterns> built = build();
    return built;
  }

  static bool is_cut(unsigned above, int edge) {
    const auto& e = Element::kEdges[edge];
    return ((above >> e[0]) & 1u) != ((above >> e[1]) & 1u);
  }

  static bool face_has_edge(int face, int edge) {
    for (int k = 0; k < Element::kFaceSizes[face]; ++k)
      if (Element::kFaceEdges[face][k] == edge) return true;
    return false;
  }

  // The cut edge of `face` other than `edge`; -1 if there is none. Faces of convex elements cut
  // by a plane have exactly two cut edges.
  static int other_cut_edge(unsigned above, int face, int edge) {
    for (int k = 0; k < Element::kFaceSizes[face]; ++k) {
      const int fe = Element::kFaceEdges[face][k];
      if (fe != edge && is_cut(above, fe)) return fe;
    }
    return -1;
  }

  static std::array<Cycle, kNumPatterns> build() {
    std::array<Cycle, kNumPatterns> result{};
    for (unsigned above = 0; above < kNumPatterns; ++above) {
      int start = -1;
      for (int e = 0; e < Element::kNumEdges && start < 0; ++e)
        if (is_cut(above, e)) start = e;
      if (start < 0) continue;
      Cycle& cycle = result[above];
      int current = start;
      int previous_face = -1;
      while (cycle.size < kMaxCutEdges) {
        cycle.edges[cycle.size++] = static_cast<std::int8_t>(current);
        int next = -1;
        for (int f = 0; f < Element::kNumFaces && next < 0; ++f) {
          if (f == previous_face || !face_has_edge(f, current)) continue;
          next = other_cut_edge(above, f, current);
          if (next >= 0) previous_face = f;
        }
        if (next < 0 || next == start) break;
        current = next;
      }
    }
    return result;
  }
};

}  // namespace warpslice
