#include "warpslice/scene/demo_phantom.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "warpslice/core/error.hpp"
#include "warpslice/elements/tet4.hpp"
#include "warpslice/tetgen/tetrahedralize.hpp"

namespace warpslice {
namespace {

TEST(DemoPhantom, PhantomMeshMatchesThePaperSizeAndLabelsTheInclusion) {
  const demo::PhantomGeometry g;
  const Mesh mesh = demo::phantom_mesh(g);
  EXPECT_GT(mesh.num_nodes(), 400u);
  EXPECT_LT(mesh.num_nodes(), 700u);
  ASSERT_EQ(mesh.labels().size(), mesh.num_elements());
  double inclusion_volume = 0.0, total = 0.0;
  const double inscribed = g.inclusion_radius * std::cos(std::numbers::pi / 12);
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    const auto& t = mesh.tets()[e];
    const auto x = mesh.rest_nodes();
    const Vec3 c = 0.25 * (x[t[0]] + x[t[1]] + x[t[2]] + x[t[3]]);
    const double r = std::hypot(c.x() - g.inclusion_x, c.z() - g.inclusion_z);
    const double v = Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) / 6.0;
    total += v;
    if (mesh.labels()[e] == demo::kInclusionLabel) {
      EXPECT_LT(r, g.inclusion_radius) << "element " << e;
      inclusion_volume += v;
    } else {
      EXPECT_EQ(mesh.labels()[e], demo::kGelLabel);
      EXPECT_GT(r, inscribed * 0.5) << "element " << e;
    }
  }
  EXPECT_NEAR(total, g.size.prod(), 1e-6 * g.size.prod());
  // A 12-gon of circumradius 8 mm: area 3 r^2, times the length.
  EXPECT_NEAR(inclusion_volume, 3.0 * 64.0 * g.size.y(), 1e-6 * g.size.prod());
}

TEST(Tetrahedralize, BadInputIsAnErrorNotACrash) {
  PiecewiseLinearComplex plc;
  plc.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  plc.facets = {{{{0, 1, 2}}}, {{{0, 1, 3}}}, {{{0, 2, 3}}}, {{{1, 2, 9}}}};
  EXPECT_THROW(tetrahedralize(plc, {}), InputError);
  plc.facets[3] = {{{1, 2, 3}}};
  plc.points[3].z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(tetrahedralize(plc, {}), InputError);
  // Two crossing triangles in an open surface: TetGen itself gives up; the caller survives.
  plc.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, -1}, {0.2, 0.2, 1}, {2, 2, 0}};
  plc.facets = {{{{0, 1, 2}}}, {{{3, 4, 5}}}, {{{0, 1, 5}}}, {{{0, 3, 4}}}};
  EXPECT_THROW(tetrahedralize(plc, {}), InputError);
  const Mesh tet = tetrahedralize(
      {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{{{0, 1, 2}}}, {{{0, 1, 3}}}, {{{0, 2, 3}}}, {{{1, 2, 3}}}}, {}},
      {});
  EXPECT_GE(tet.num_elements(), 1u);
}

TEST(DemoPhantom, ProbePlaneHangsFromTheIndentedProbeFace) {
  const demo::PhantomGeometry g;
  const auto probe = demo::probe_face(g, 30.0, 10.0);
  const ImagePlane p = demo::probe(g, 30.0, 10.0).image_plane();
  EXPECT_EQ(p.size[0], 223);
  EXPECT_EQ(p.size[1], 412);
  const Vec3 top_centre = p.pixel_centre(111, 0);
  EXPECT_LT((top_centre - (probe.centre + 10.0 * probe.axis)).norm(), 1e-9);
  EXPECT_NEAR(p.v.dot(Vec3(0, 0, -1)), std::cos(std::numbers::pi / 6), 1e-12);
}

}  // namespace
}  // namespace warpslice
