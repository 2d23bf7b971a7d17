#include "warpslice/scene/demo_phantom.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "warpslice/core/error.hpp"
#include "warpslice/meshing/structured_mesh.hpp"
#include "warpslice/modalities/speckle_volume.hpp"
#if WARPSLICE_SCENE_WITH_TETGEN
#include "warpslice/tetgen/tetrahedralize.hpp"
#endif

namespace warpslice::demo {
namespace {

constexpr int kCircleSegments = 12;

}  // namespace

// The one place of the scene floor that meshes with TetGen (AGPL-3+): built without it
// (-DWARPSLICE_WITH_TETGEN=OFF), scenes, the player and the Python module carry no AGPL code,
// and a scene that asks for the phantom's tets is told to give a mesh file instead.
#if WARPSLICE_SCENE_WITH_TETGEN
Mesh phantom_mesh(const PhantomGeometry& g, double max_volume, double max_radius_edge_ratio, bool quadratic) {
  PiecewiseLinearComplex plc;
  // Box corners: index bit 0 -> x, bit 1 -> y, bit 2 -> z.
  for (int c = 0; c < 8; ++c)
    plc.points.emplace_back(c & 1 ? g.size.x() : 0.0, c & 2 ? g.size.y() : 0.0, c & 4 ? g.size.z() : 0.0);
  // Inclusion circles on the front (y = 0) and back (y = size.y) faces.
  const auto circle = [&](double y) {
    std::vector<std::int32_t> ids;
    for (int s = 0; s < kCircleSegments; ++s) {
      const double a = 2.0 * std::numbers::pi * s / kCircleSegments;
      ids.push_back(static_cast<std::int32_t>(plc.points.size()));
      plc.points.emplace_back(g.inclusion_x + g.inclusion_radius * std::cos(a), y,
                              g.inclusion_z + g.inclusion_radius * std::sin(a));
    }
    return ids;
  };
  const auto front = circle(0.0), back = circle(g.size.y());
  plc.facets.push_back({{{0, 1, 3, 2}}});  // bottom z = 0
  PiecewiseLinearComplex::Facet top{{{4, 5, 7, 6}}};
  for (double dx = -g.contact_half_length; dx <= g.contact_half_length + 1e-9; dx += g.contact_spacing)
    for (double dy = -g.contact_half_width; dy <= g.contact_half_width + 1e-9; dy += g.contact_spacing) {
      top.polygons.push_back({static_cast<std::int32_t>(plc.points.size())});
      plc.points.emplace_back(g.size.x() / 2 + dx, g.size.y() / 2 + dy, g.size.z());
    }
  plc.facets.push_back(top);
  plc.facets.push_back({{{0, 2, 6, 4}}});         // x = 0
  plc.facets.push_back({{{1, 3, 7, 5}}});         // x = max
  plc.facets.push_back({{{0, 1, 5, 4}, front}});  // y = 0, with the inclusion's outline embedded
  plc.facets.push_back({{{2, 3, 7, 6}, back}});   // y = max
  for (int s = 0; s < kCircleSegments; ++s) {
    const int t = (s + 1) % kCircleSegments;
    plc.facets.push_back({{{front[s], front[t], back[t], back[s]}}});
  }
  plc.regions.push_back({Vec3(2.0, g.size.y() / 2, 2.0), kGelLabel});
  plc.regions.push_back({Vec3(g.inclusion_x, g.size.y() / 2, g.inclusion_z), kInclusionLabel});
  TetgenOptions options;
  options.max_volume = max_volume;
  options.max_radius_edge_ratio = max_radius_edge_ratio;
  options.quadratic = quadratic;
  return tetrahedralize(plc, options);
}
#else
Mesh phantom_mesh(const PhantomGeometry&, double, double, bool) {
  throw InputError(
      "the demo phantom's tetrahedra are TetGen's, and this build has no TetGen (WARPSLICE_WITH_TETGEN=OFF): give "
      "the scene a mesh file instead");
}
#endif

namespace {

SpeckleVolumeOptions phantom_speckle_options(const PhantomGeometry& g, double lateral_spacing,
                                             const std::function<void(double)>& progress) {
  SpeckleVolumeOptions o;
  o.geometry.spacing = {lateral_spacing, 2.0 * lateral_spacing, lateral_spacing};
  for (int a = 0; a < 3; ++a)
    o.geometry.size[a] = static_cast<std::int64_t>(std::floor(g.size[a] / o.geometry.spacing[a])) + 1;
  o.echogenicity = [g](const Vec3& p) { return g.in_inclusion(p) ? 0.35 : 1.0; };
  o.progress = progress;
  o.seed = kPhantomSpeckleSeed;
  return o;
}

}  // namespace

Volume phantom_bmode_volume(const PhantomGeometry& g, double lateral_spacing,
                            const std::function<void(double)>& progress) {
  return make_speckle_volume(phantom_speckle_options(g, lateral_spacing, progress));
}

Volume phantom_envelope_volume(const PhantomGeometry& g, double lateral_spacing,
                               const std::function<void(double)>& progress, std::uint64_t seed) {
  SpeckleVolumeOptions options = phantom_speckle_options(g, lateral_spacing, progress);
  options.seed = seed;
  return make_speckle_envelope(options);
}

Mesh phantom_hex_mesh(const PhantomGeometry& geometry, double cell) {
  const std::array<int, 3> cells{static_cast<int>(std::lround(geometry.size.x() / cell)),
                                 static_cast<int>(std::lround(geometry.size.y() / cell)),
                                 static_cast<int>(std::lround(geometry.size.z() / cell))};
  Mesh mesh = structured_hex_mesh(cells, geometry.size.cwiseQuotient(Vec3(cells[0], cells[1], cells[2])), Vec3::Zero());
  std::vector<std::int32_t> labels;
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    Vec3 centre = Vec3::Zero();
    for (std::int32_t n : mesh.element_nodes(e)) centre += mesh.rest_nodes()[n] / 8.0;
    labels.push_back(geometry.in_inclusion(centre) ? kInclusionLabel : kGelLabel);
  }
  mesh.set_labels(std::move(labels), "hexahedral phantom");
  return mesh;
}

MaterialMap phantom_materials(const Mesh& mesh) {
  MaterialMap m;
  m.materials = {{"gel", 15.0, 0.48}, {"inclusion", 5.0, 0.48}};
  for (std::int32_t label : mesh.labels()) m.element_material.push_back(label == kInclusionLabel ? 1 : 0);
  return m;
}

std::vector<std::int32_t> bottom_nodes(const Mesh& mesh) {
  std::vector<std::int32_t> nodes;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (mesh.rest_nodes()[n].z() == 0.0) nodes.push_back(static_cast<std::int32_t>(n));
  return nodes;
}

Probe probe(const PhantomGeometry& g, double tilt_deg, double depth) {
  const double tilt = tilt_deg * std::numbers::pi / 180.0;
  Probe p;
  p.shape = LinearProbe{38.0};
  p.depth_mm = 70.0;
  p.spacing_mm = 0.17;
  p.elevation_mm = 10.0;
  p.pose.axis = {0.0, std::sin(tilt), -std::cos(tilt)};
  p.pose.lateral = {1.0, 0.0, 0.0};
  p.pose.centre = Vec3(g.size.x() / 2, g.size.y() / 2, g.size.z()) + depth * p.pose.axis;
  return p;
}

ProbeFace probe_face(const PhantomGeometry& g, double tilt_deg, double depth) {
  return probe(g, tilt_deg, depth).contact_face(depth);
}

IndentationParameters probe_indentation(const PhantomGeometry& g, double tilt_deg, double depth) {
  const ProbeFace face = probe_face(g, tilt_deg, depth);
  IndentationParameters p;
  p.contact_centre = face.centre;
  p.axis = face.axis;
  p.lateral = face.lateral;
  p.depth = face.depth;
  p.half_length = face.half_length;
  p.falloff = 12.0;
  p.bottom_z = 0.0;
  p.top_z = g.size.z();
  return p;
}
}  // namespace warpslice::demo
