#include "wireframe_view.hpp"

#include <algorithm>
#include <cmath>

namespace warpslice::probe_demo {

WireframeView::WireframeView(const Mesh& mesh) {
  // Edges of the boundary faces, each once.
  for (const BoundaryFace& f : mesh.boundary_faces()) {
    const auto face = mesh.face_corners(f.element, f.face);
    const int corners = face[3] < 0 ? 3 : 4;
    for (int c = 0; c < corners; ++c) {
      std::int32_t a = face[c], b = face[(c + 1) % corners];
      if (a > b) std::swap(a, b);
      m_edges.emplace_back(a, b);
    }
  }
  std::sort(m_edges.begin(), m_edges.end());
  m_edges.erase(std::unique(m_edges.begin(), m_edges.end()), m_edges.end());
  const auto [lo, hi] = mesh.rest_bounds();
  m_target = 0.5 * (lo + hi);
  m_distance = 2.0 * (hi - lo).norm();
}

void WireframeView::draw(std::span<const Vec3> x, const ImagePlane& plane, std::span<const Vec3> probe_face,
                         std::span<const Vec3> fan) {
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImVec2 size = ImGui::GetContentRegionAvail();
  size.x = std::max(size.x, 64.0f), size.y = std::max(size.y, 64.0f);
  ImGui::InvisibleButton("view", size);
  if (ImGui::IsItemActive()) {
    const ImVec2 d = ImGui::GetIO().MouseDelta;
    m_yaw -= 0.01 * d.x;
    m_pitch = std::clamp(m_pitch + 0.01 * d.y, -1.5, 1.5);
  }
  if (ImGui::IsItemHovered()) m_distance *= std::pow(0.9, ImGui::GetIO().MouseWheel);
  // Orbit camera looking at the target, z up.
  const Vec3 eye = m_target + m_distance * Vec3(std::cos(m_pitch) * std::cos(m_yaw),
                                                std::cos(m_pitch) * std::sin(m_yaw), std::sin(m_pitch));
  const Vec3 forward = (m_target - eye).normalized();
  const Vec3 right = forward.cross(Vec3(0, 0, 1)).normalized();
  const Vec3 up = right.cross(forward);
  const double focal = 1.2 * std::min(size.x, size.y);
  const auto project = [&](const Vec3& p) {
    const Vec3 r = p - eye;
    const double depth = std::max(1e-3, r.dot(forward));
    return ImVec2(origin.x + 0.5f * size.x + static_cast<float>(focal * r.dot(right) / depth),
                  origin.y + 0.5f * size.y - static_cast<float>(focal * r.dot(up) / depth));
  };
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->PushClipRect(origin, ImVec2(origin.x + size.x, origin.y + size.y), true);
  draw->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y), IM_COL32(24, 26, 30, 255));
  for (const auto& [a, b] : m_edges) draw->AddLine(project(x[a]), project(x[b]), IM_COL32(150, 160, 175, 120));
  // The image plane's outline, and the probe's face.
  const Vec3 du = plane.u * plane.spacing[0] * double(plane.size[0] - 1),
             dv = plane.v * plane.spacing[1] * double(plane.size[1] - 1);
  const ImVec2 corners[4] = {project(plane.origin), project(plane.origin + du), project(plane.origin + du + dv),
                             project(plane.origin + dv)};
  draw->AddPolyline(corners, 4, IM_COL32(90, 200, 255, 110), ImDrawFlags_Closed, 1.0f);
  std::vector<ImVec2> outline;
  for (const Vec3& p : fan) outline.push_back(project(p));
  if (outline.size() >= 3) {
    // The fan is not convex seen at an angle: fill it as triangles from its first point.
    for (std::size_t k = 1; k + 1 < outline.size(); ++k)
      draw->AddTriangleFilled(outline[0], outline[k], outline[k + 1], IM_COL32(90, 200, 255, 40));
    draw->AddPolyline(outline.data(), static_cast<int>(outline.size()), IM_COL32(90, 200, 255, 255), ImDrawFlags_Closed,
                      2.0f);
  }
  for (std::size_t k = 0; k + 1 < probe_face.size(); ++k)
    draw->AddLine(project(probe_face[k]), project(probe_face[k + 1]), IM_COL32(255, 190, 60, 255), 3.0f);
  draw->PopClipRect();
}

}  // namespace warpslice::probe_demo
