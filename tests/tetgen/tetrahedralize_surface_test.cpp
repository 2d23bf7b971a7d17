// Tets inside closed surfaces: the volume is filled exactly (straight-sided surfaces), the size
// bound holds, -o2 gives 10-node tets with their mid-edge nodes where VTK expects them, and a
// surface TetGen cannot mesh is an error, not a crash.
#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "surface_fixtures.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/elements/tet10.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/tetgen/tetrahedralize.hpp"

namespace warpslice {
namespace {

double mesh_volume(const Mesh& mesh) {
  double v = 0.0;
  const auto x = mesh.rest_nodes();
  for (const auto& t : mesh.tets()) v += Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) / 6.0;
  return v;
}

TriangleSurface write_and_read(const std::filesystem::path& path, const std::string& text) {
  testing::write_text(path, text);
  return read_surface_file(path);
}

TEST(TetrahedralizeSurface, FillsTheCubeAndTheSphereWithinTheSizeBound) {
  const auto dir = testing::scratch_dir("tetgen_surfaces");
  const TriangleSurface cube = write_and_read(dir / "cube.obj", testing::obj_text(testing::cube_soup(2.0)));
  const TriangleSurface sphere =
      write_and_read(dir / "sphere.stl", testing::stl_binary_bytes(testing::icosphere(2, 10.0, Vec3(5, 5, 5))));
  for (const auto& [surface, bound] : {std::pair{&cube, 0.05}, std::pair{&sphere, 20.0}}) {
    TetgenOptions options;
    options.max_volume = bound;
    const Mesh mesh = tetrahedralize(*surface, options);
    EXPECT_EQ(mesh.element_type(), ElementType::Tet4);
    EXPECT_NEAR(mesh_volume(mesh), enclosed_volume(*surface), 1e-9 * enclosed_volume(*surface)) << surface->source;
    double largest = 0.0;
    const auto x = mesh.rest_nodes();
    for (const auto& t : mesh.tets())
      largest = std::max(largest, Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) / 6.0);
    EXPECT_LE(largest, bound * (1 + 1e-9)) << surface->source;
    EXPECT_GT(mesh.num_elements(), static_cast<std::size_t>(0.5 * enclosed_volume(*surface) / bound))
        << surface->source;
  }
}

TEST(TetrahedralizeSurface, QuadraticOutputPutsEveryMidEdgeNodeWhereVtkExpectsIt) {
  const auto dir = testing::scratch_dir("tetgen_quadratic");
  const TriangleSurface sphere = write_and_read(dir / "sphere.off", testing::off_text(testing::icosphere(1, 4.0)));
  TetgenOptions options;
  options.max_volume = 2.0;
  options.quadratic = true;
  const Mesh quadratic = tetrahedralize(sphere, options);
  ASSERT_EQ(quadratic.element_type(), ElementType::Tet10);
  EXPECT_NEAR(mesh_volume(quadratic), enclosed_volume(sphere), 1e-9 * enclosed_volume(sphere));
  const auto x = quadratic.rest_nodes();
  for (std::size_t e = 0; e < quadratic.num_elements(); ++e) {
    const auto n = quadratic.element_nodes(e);
    for (int edge = 0; edge < 6; ++edge)
      ASSERT_LT((x[n[4 + edge]] - 0.5 * (x[n[Tet10::kEdges[edge][0]]] + x[n[Tet10::kEdges[edge][1]]])).norm(), 1e-12)
          << "element " << e << ", edge " << edge;
  }
  options.quadratic = false;
  const Mesh linear = tetrahedralize(sphere, options);
  EXPECT_EQ(quadratic.num_nodes(), linear.num_nodes() + linear.edges().size());  // one node per edge
}

TEST(TetrahedralizeSurface, SelfIntersectingSurfaceIsAnErrorNamingTheFile) {
  const auto dir = testing::scratch_dir("tetgen_bad");
  // Two closed cubes that overlap, in one file: closed and manifold, but not the boundary of a
  // volume. TetGen fails on it inside its own process.
  testing::PolygonSoup soup = testing::cube_soup(2.0);
  const testing::PolygonSoup second = testing::cube_soup(2.0);
  for (const Vec3& p : second.points) soup.points.push_back(p + Vec3(1, 1, 1));
  for (auto f : second.faces) {
    for (int& v : f) v += 8;
    soup.faces.push_back(f);
  }
  const TriangleSurface surface = write_and_read(dir / "overlap.off", testing::off_text(soup));
  try {
    tetrahedralize(surface, TetgenOptions{});
    FAIL() << "meshed a self-intersecting surface";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("overlap.off"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace warpslice
