#include "warpslice/models/analytic_field.hpp"

#include <gtest/gtest.h>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/elements/tet4.hpp"

namespace warpslice {
namespace {

TEST(AffineMap, InverseUndoesTheMap) {
  Mat3 a;
  a << 1.1, 0.2, 0, -0.1, 0.9, 0.3, 0.05, 0, 1.2;
  const AffineMap f(a, Vec3(1, 2, 3));
  const Vec3 X(0.3, -2, 5);
  EXPECT_LT((f.rest(f.deformed(X)) - X).norm(), 1e-12);
  EXPECT_THROW(AffineMap(Mat3::Zero(), Vec3::Zero()), InputError);
}

TEST(IndentationField, PushesTheSurfaceUnderTheProbeAndFixesTheBottom) {
  IndentationParameters p;
  p.depth = 8.0;
  EXPECT_NEAR(indentation_displacement(p, p.contact_centre).z(), -8.0, 1e-12);
  EXPECT_NEAR(indentation_displacement(p, Vec3(30, 45, 0)).norm(), 0.0, 1e-12);
  EXPECT_LT(indentation_displacement(p, Vec3(30, 45 + 40, 90)).norm(), 0.1);
}

TEST(IndentationField, DoesNotInvertTheDemoBlockAtTenMillimetres) {
  IndentationParameters p;
  p.depth = 10.0;
  p.axis = Vec3(0, std::sin(0.785398), -std::cos(0.785398));
  const Mesh mesh = testing::box_mesh(12, 18, 18, 5.0);
  const auto x = indentation_field(mesh, p).deformed_nodes();
  for (const auto& t : mesh.tets()) ASSERT_GT(Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]), 0.0);
}

TEST(AnalyticFields, RigidRotationAndBendingAreExactAtTheNodes) {
  const Mesh mesh = testing::box_mesh(4, 1, 1, 1.0);
  const auto rotation = rigid_rotation_field(mesh, Vec3(0, 0, 1), 0.5, Vec3(1, 0, 0));
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3 x = mesh.rest_nodes()[n] + rotation.displacements()[n];
    EXPECT_NEAR((x - Vec3(1, 0, 0)).norm(), (mesh.rest_nodes()[n] - Vec3(1, 0, 0)).norm(), 1e-12);
  }
  // Bending keeps the neutral axis's length and moves its points onto a circle of radius R.
  const auto bend = bending_field(mesh, 0.1, 0.0);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3 X = mesh.rest_nodes()[n];
    const Vec3 x = X + bend.displacements()[n];
    EXPECT_NEAR((x - Vec3(0, X.y(), 10.0)).norm(), 10.0 - X.z(), 1e-12);
  }
  BoundaryConditions bc;
  bc.fixed = {0};
  EXPECT_THROW(AnalyticField(rotation).set_boundary_conditions(bc), InputError);
}

}  // namespace
}  // namespace warpslice
