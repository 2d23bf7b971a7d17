#include "warpslice/models/probe_contact.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

TEST(ProbeContact, FlatProbeMovesTheTopNodesUnderItsFaceOntoTheFace) {
  const Mesh mesh = structured_tet_mesh({8, 8, 4}, Vec3(1, 1, 1), Vec3::Zero());
  ProbeFace p;
  p.centre = {4, 4, 4};
  p.half_length = 2.0;
  p.half_width = 1.0;
  p.depth = 0.5;
  const auto contact = probe_contact(mesh, p);
  EXPECT_EQ(contact.size(), 5u * 3u);  // x in [2, 6], y in [3, 5] on the top surface
  for (const auto& c : contact) {
    const Vec3& x = mesh.rest_nodes()[c.node];
    EXPECT_EQ(x.z(), 4.0);
    EXPECT_LE(std::abs(x.x() - 4), 2.0);
    EXPECT_EQ(*c.u[2], -0.5);
    EXPECT_EQ(*c.u[0], 0.0);
  }
  EXPECT_TRUE(probe_contact(mesh, ProbeFace{{p.centre, p.axis, p.lateral}, 2.0, 1.0, 0.0, 0.0}).empty());
  EXPECT_EQ(probe_candidates(mesh, p, 0.5).size(), contact.size());
}

TEST(ProbeContact, CurvedProbeTouchesItsCentreFirst) {
  const Mesh mesh = structured_tet_mesh({8, 8, 4}, Vec3(1, 1, 1), Vec3::Zero());
  ProbeFace p;
  p.centre = {4, 4, 4};
  p.half_length = 3.0;
  p.half_width = 0.5;
  p.radius = 5.0;
  p.depth = 0.5;
  // The face at s = 2 recedes by 5 - sqrt(21) = 0.417 mm, at s = 3 by 1 mm: not touching.
  const auto contact = probe_contact(mesh, p);
  ASSERT_EQ(contact.size(), 5u);
  for (const auto& c : contact) {
    const double s = mesh.rest_nodes()[c.node].x() - 4;
    EXPECT_NEAR(*c.u[2], -(0.5 - (5 - std::sqrt(25 - s * s))), 1e-12);
  }
  p.radius = 2.0;
  EXPECT_THROW(probe_contact(mesh, p), InputError);
  p.radius = 0.0;
  p.lateral = p.axis;
  EXPECT_THROW(probe_contact(mesh, p), InputError);
}

}  // namespace
}  // namespace warpslice
