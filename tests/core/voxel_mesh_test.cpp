// Hexahedra from a labelled voxel volume: one per voxel or block, at the voxel corners, labelled.
#include "warpslice/meshing/voxel_mesh.hpp"

#include <gtest/gtest.h>

#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

// 4 x 3 x 2 voxels of 2 x 1 x 3 mm from (10, 20, 30): label 1 in x < 2, label 2 at x = 3, else 0.
Volume labelled_volume(float odd = 0.0f) {
  VolumeGeometry g;
  g.size = {4, 3, 2};
  g.spacing = {2.0, 1.0, 3.0};
  g.origin = {10.0, 20.0, 30.0};
  std::vector<std::uint8_t> v;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) v.push_back(i < 2 ? 1 : i == 3 ? 2 : 0);
  if (odd != 0.0f) {
    std::vector<float> f(v.begin(), v.end());
    f[5] = odd;
    return Volume(g, std::move(f), "labels.mha");
  }
  return Volume(g, std::move(v), "labels.mha");
}

TEST(VoxelMesh, OneHexahedronPerLabelledVoxelAtItsCornersWithItsLabel) {
  const Mesh mesh = hex_mesh_from_labels(labelled_volume(), {}, "labels.mha");
  EXPECT_EQ(mesh.element_type(), ElementType::Hex8);
  ASSERT_EQ(mesh.num_elements(), 3u * 3 * 2);  // 2 + 1 labelled columns of 3 x 2 voxels
  std::size_t ones = 0;
  for (std::int32_t l : mesh.labels()) ones += l == 1;
  EXPECT_EQ(ones, 2u * 3 * 2);
  const auto [lo, hi] = mesh.rest_bounds();
  EXPECT_LT((lo - Vec3(9.0, 19.5, 28.5)).norm(), 1e-12);   // corner of voxel (0, 0, 0)
  EXPECT_LT((hi - Vec3(17.0, 22.5, 34.5)).norm(), 1e-12);  // far corner of voxel (3, 2, 1)
  // x = 2 is empty: label 1 (x < 2) and label 2 (x = 3) are two separate boxes.
  std::size_t boundary = mesh.boundary_faces().size();
  EXPECT_EQ(boundary, 2u * (2 * 3 + 2 * 2 + 3 * 2) + 2u * (1 * 3 + 1 * 2 + 3 * 2));
}

TEST(VoxelMesh, BlocksTakeTheirMostFrequentLabelAndOnlyChosenLabelsAreMeshed) {
  VoxelMeshOptions options;
  options.block = 2;
  const Mesh blocks = hex_mesh_from_labels(labelled_volume(), options, "labels.mha");
  ASSERT_EQ(blocks.num_elements(), 2u * 2 * 1);  // 2 x 2 x 1 blocks, all holding some label
  EXPECT_EQ(blocks.labels()[0], 1);
  EXPECT_EQ(blocks.labels()[1], 2);  // x = 2 empty, x = 3 label 2
  options.block = 1;
  options.labels = {2};
  EXPECT_EQ(hex_mesh_from_labels(labelled_volume(), options, "labels.mha").num_elements(), 3u * 2);
  options.labels = {7};
  EXPECT_THROW(hex_mesh_from_labels(labelled_volume(), options, "labels.mha"), InputError);
}

TEST(VoxelMesh, NonIntegerLabelsAreAnErrorNamingTheVoxel) {
  try {
    hex_mesh_from_labels(labelled_volume(1.5f), {}, "labels.mha");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("labels.mha: voxel (1, 1, 0) holds 1.5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace warpslice
