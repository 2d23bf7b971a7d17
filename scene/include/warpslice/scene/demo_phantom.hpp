#pragma once
// The built-in demo scene, after Goksel & Salcudean (IEEE TMI 2009), section IV: a gelatin
// block with a soft cylindrical inclusion, tetrahedralized with TetGen, a synthetic B-mode
// reference volume of it, and a probe pressing into its top at a tilt.
#include <cstdint>
#include <functional>

#include "warpslice/core/image_plane.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/core/volume.hpp"
#include "warpslice/modalities/probe.hpp"
#include "warpslice/models/analytic_field.hpp"
#include "warpslice/models/material.hpp"
#include "warpslice/models/probe_contact.hpp"

namespace warpslice::demo {

/// Block [0, 60] x [0, 90] x [0, 90] mm (lateral x, elevational y, depth axis z with the top at
/// z = 90); a cylinder along y of radius 8 mm with its axis at x = 30, z = 55.
struct PhantomGeometry {
  Vec3 size{60.0, 90.0, 90.0};
  double inclusion_radius = 8.0;
  double inclusion_x = 30.0;
  double inclusion_z = 55.0;
  /// Points embedded in the top surface under the probe (the paper meshed with nodes where the
  /// probe touches): a grid over the probe's footprint at every demo tilt.
  double contact_half_length = 20.0, contact_half_width = 10.0, contact_spacing = 5.0;
  bool in_inclusion(const Vec3& p) const {
    const double dx = p.x() - inclusion_x, dz = p.z() - inclusion_z;
    return dx * dx + dz * dz < inclusion_radius * inclusion_radius;
  }
};

constexpr int kGelLabel = 1;
constexpr int kInclusionLabel = 2;

/// TetGen mesh of the phantom, labelled gel / inclusion. The defaults give about the paper's
/// size (493 nodes, 1921 tets); smaller max_volume (mm^3) refines it. `quadratic`: 10-node tets
/// (TetGen's -o2).
Mesh phantom_mesh(const PhantomGeometry& geometry, double max_volume = 1500.0, double max_radius_edge_ratio = 2.0,
                  bool quadratic = false);

/// The phantom as hexahedra of side `cell` mm (structured), each labelled gel or inclusion by
/// its centre: the inclusion's outline is a staircase at this resolution.
Mesh phantom_hex_mesh(const PhantomGeometry& geometry, double cell);

/// Convolution-model B-mode volume of the phantom (uint8), voxel spacing `lateral_spacing` along
/// x and z and twice that along y (elevation).
Volume phantom_bmode_volume(const PhantomGeometry& geometry, double lateral_spacing,
                            const std::function<void(double)>& progress = {});

/// The seed of the phantom's speckle (the demo's, the benchmarks', a scene's without one).
inline constexpr std::uint64_t kPhantomSpeckleSeed = 20090101;

/// The same phantom's speckle envelope (float32, median 1), for the ultrasound display chain;
/// another `seed` gives another speckle realisation of the same phantom.
Volume phantom_envelope_volume(const PhantomGeometry& geometry, double lateral_spacing,
                               const std::function<void(double)>& progress = {},
                               std::uint64_t seed = kPhantomSpeckleSeed);

/// The paper's materials: gel 15 kPa, inclusion 5 kPa, Poisson's ratio 0.48 for both.
MaterialMap phantom_materials(const Mesh& mesh);
/// Nodes on the bottom face (z = 0), held fixed.
std::vector<std::int32_t> bottom_nodes(const Mesh& mesh);

/// The paper's linear probe (38 x 10 mm face; 70 mm deep, 0.17 mm pixels: 223 x 412) on the top
/// surface at the block's centre, tilted by `tilt_deg` about its lateral axis and pressed `depth`
/// mm along its own axis: its pose is where the pressed face is.
Probe probe(const PhantomGeometry& geometry, double tilt_deg, double depth);
/// That probe's face as a contact (probe(...).contact_face(depth)).
ProbeFace probe_face(const PhantomGeometry& geometry, double tilt_deg, double depth);
/// An analytic stand-in for the same indentation (no solver), used by the benchmarks.
IndentationParameters probe_indentation(const PhantomGeometry& geometry, double tilt_deg, double depth);

}  // namespace warpslice::demo
