#pragma once
// Hexahedral meshes from a labelled voxel volume (the voxel model of the second seed paper):
// one hexahedron per voxel, or per block of voxels, with the label as material id.
#include <cstdint>
#include <functional>
#include <vector>

#include "warpslice/core/mesh.hpp"
#include "warpslice/core/volume.hpp"

namespace warpslice {

struct VoxelMeshOptions {
  /// Voxels per hexahedron edge: each block of block^3 voxels becomes one hexahedron, labelled
  /// with its most frequent non-background label (ties: the smaller label).
  int block = 1;
  /// Labels to mesh; empty: every label other than `background`.
  std::vector<std::int32_t> labels;
  std::int32_t background = 0;
};

/// Hexahedra whose corners are the voxel (block) corners in world coordinates, sharing nodes
/// across faces; labels() holds each element's label. `progress(fraction)` is called per slab.
/// Throws InputError naming `source` if no voxel is meshed or a voxel value is not an integer.
Mesh hex_mesh_from_labels(const Volume& labels, const VoxelMeshOptions& options, const std::string& source,
                          const std::function<void(double)>& progress = {});

}  // namespace warpslice
