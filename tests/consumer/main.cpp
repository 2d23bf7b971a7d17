// Slices a one-tet mesh through the installed library and checks the pixel it covers.
#include <cstdio>

#include <warpslice/core/slicer.hpp>

int main() {
  using namespace warpslice;
  const Mesh mesh({{0, 0, 0}, {4, 0, 0}, {0, 4, 0}, {0, 0, 4}}, {{0, 1, 2, 3}});
  VolumeGeometry g;
  g.size = {5, 5, 5};
  std::vector<float> voxels(125);
  for (std::size_t k = 0; k < voxels.size(); ++k) voxels[k] = static_cast<float>(k % 5);  // value = x index
  const Volume volume(g, voxels);
  ImagePlane plane;
  plane.origin = {0.5, 0.5, 1.0};
  plane.size = {4, 4};
  Slicer slicer(mesh, volume);
  SliceImage image;
  SliceOptions options;
  options.element_ids = true;
  const std::vector<Vec3> x(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  slicer.slice(plane, x, options, image);
  const bool ok = image.element_ids[0] == 0 && image.intensity[1] == 1.5f && image.element_ids[15] == -1;
  std::printf("consumer: %s\n", ok ? "ok" : "wrong image");
  return ok ? 0 : 1;
}
