#include "warpslice/models/analytic_field.hpp"

#include <gtest/gtest.h>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

TEST(AffineField, InverseUndoesTheMap) {
  Mat3 a;
  a << 1.1, 0.2, 0, -0.1, 0.9, 0.3, 0.05, 0, 1.2;
  const AffineField f(a, Vec3(1, 2, 3));
  const Vec3 X(0.3, -2, 5);
  EXPECT_LT((f.rest(f.deformed(X)) - X).norm(), 1e-12);
  EXPECT_THROW(AffineField(Mat3::Zero(), Vec3::Zero()), InputError);
}

TEST(IndentationField, PushesTheSurfaceUnderTheProbeAndFixesTheBottom) {
  IndentationParameters p;
  p.depth = 8.0;
  const IndentationField f(p);
  EXPECT_NEAR(f.displacement(p.contact_centre).z(), -8.0, 1e-12);
  EXPECT_NEAR(f.displacement(Vec3(30, 45, 0)).norm(), 0.0, 1e-12);
  EXPECT_LT(f.displacement(Vec3(30, 45 + 40, 90)).norm(), 0.1);
}

TEST(IndentationField, DoesNotInvertTheDemoBlockAtTenMillimetres) {
  IndentationParameters p;
  p.depth = 10.0;
  p.axis = Vec3(0, std::sin(0.785398), -std::cos(0.785398));
  const IndentationField f(p);
  const Mesh mesh = testing::box_mesh(12, 18, 18, 5.0);
  const auto x = f.deformed_nodes(mesh);
  for (const auto& t : mesh.tets()) ASSERT_GT(Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]), 0.0);
}

}  // namespace
}  // namespace warpslice
