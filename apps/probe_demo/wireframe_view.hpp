#pragma once
// A 3-D view drawn with ImGui's draw list: the deformed mesh's boundary edges, the probe's face
// and its image plane's outline, projected on the CPU by an orbit camera. No shaders: the
// OpenGL 3 backend that draws the interface draws the view too.
#include <span>
#include <utility>
#include <vector>

#include <imgui.h>

#include "warpslice/core/image_plane.hpp"
#include "warpslice/core/mesh.hpp"

namespace warpslice::probe_demo {

class WireframeView {
 public:
  explicit WireframeView(const Mesh& mesh);
  /// Draws into the current ImGui window's remaining area; dragging orbits, the wheel zooms.
  /// `fan`: the field of view's outline in world coordinates (a closed polygon).
  void draw(std::span<const Vec3> deformed_nodes, const ImagePlane& plane, std::span<const Vec3> probe_face,
            std::span<const Vec3> fan);

 private:
  std::vector<std::pair<std::int32_t, std::int32_t>> m_edges;  // boundary edges, node pairs
  Vec3 m_target;
  double m_distance, m_yaw = 0.6, m_pitch = 0.5;
};

}  // namespace warpslice::probe_demo
