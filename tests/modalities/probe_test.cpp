// Probes: their fields of view against an independent membership test in world coordinates, their
// image planes, their files, and the slicer never sampling a pixel outside the field of view.
#include "warpslice/modalities/probe.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "random_poses.hpp"
#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/modalities/probe_file.hpp"

namespace warpslice {
namespace {

constexpr double kPi = std::numbers::pi;

using testing::random_pose;

Probe random_probe(int type, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Probe p;
  p.depth_mm = 20.0 + 100.0 * u(rng);
  p.spacing_mm = 0.4 + 0.6 * u(rng);
  if (type == 0) p.shape = LinearProbe{10.0 + 40.0 * u(rng)};
  if (type == 1) p.shape = CurvilinearProbe{10.0 + 60.0 * u(rng), 20.0 + 150.0 * u(rng)};
  if (type == 2) p.shape = PhasedProbe{20.0 + 150.0 * u(rng), 20.0};
  return p;
}

// Membership and distance to the boundary written independently of the library: polar angle by
// atan2, from the world position of the pixel centre. Returns the signed distance (mm) to the
// field of view's boundary, positive inside.
double signed_distance_inside(const Probe& p, const Vec3& world) {
  const Vec3 r = world - p.pose.centre;
  const double x = r.dot(p.pose.lateral), y = r.dot(p.pose.axis);
  const double d = p.depth_mm;
  if (const auto* s = std::get_if<LinearProbe>(&p.shape)) return std::min({s->width_mm / 2 - std::abs(x), y, d - y});
  const bool convex = std::holds_alternative<CurvilinearProbe>(p.shape);
  const double radius = convex ? std::get<CurvilinearProbe>(p.shape).radius_mm : 0.0;
  const double half =
      (convex ? std::get<CurvilinearProbe>(p.shape).fov_deg : std::get<PhasedProbe>(p.shape).fov_deg) * kPi / 360.0;
  const double ya = y + radius, distance = std::hypot(x, ya);
  const double angle = std::atan2(std::abs(x), ya);
  // Distance to the side ray: perpendicular if the point projects onto it, else to the apex.
  const double side =
      angle <= half ? distance * std::sin(half - angle) : -distance * std::sin(std::min(angle - half, kPi / 2));
  return std::min({side, distance - radius, radius + d - distance});
}

TEST(Probe, FieldOfViewMatchesAnIndependentMembershipTestOnRandomPoses) {
  std::mt19937_64 rng(9);
  for (int type = 0; type < 3; ++type)
    for (int trial = 0; trial < 12; ++trial) {
      Probe p = random_probe(type, rng);
      p.pose = random_pose(rng);
      const ImagePlane plane = p.image_plane();
      const PixelMask mask = p.field_of_view();
      ASSERT_EQ(mask.width(), plane.size[0]);
      ASSERT_EQ(mask.height(), plane.size[1]);
      std::int64_t inside = 0, ambiguous = 0;
      std::vector<bool> column_used(plane.size[0], false), row_used(plane.size[1], false);
      for (std::int64_t j = 0; j < plane.size[1]; ++j)
        for (std::int64_t i = 0; i < plane.size[0]; ++i) {
          const double distance = signed_distance_inside(p, plane.pixel_centre(double(i), double(j)));
          const bool in = mask.contains(i, j);
          inside += in;
          if (in) column_used[i] = row_used[j] = true;
          // Rounding of the world position can move a pixel on the edge either way by a few ulps.
          if (std::abs(distance) < 1e-9) {
            ++ambiguous;
            continue;
          }
          ASSERT_EQ(in, distance > 0.0) << probe_type_name(p.type()) << " trial " << trial << " pixel " << i << ", "
                                        << j << " distance " << distance;
        }
      EXPECT_EQ(inside, mask.num_pixels());
      // The image is the smallest grid of pixel centres around the field of view's bounding box
      // (its extreme corners may still fall between pixel centres, leaving a border column empty).
      const auto g = p.grid();
      const double s = p.spacing_mm, depth = p.depth_mm;
      double half_width = 0.0, top = 0.0;
      if (const auto* l = std::get_if<LinearProbe>(&p.shape)) half_width = l->width_mm / 2;
      if (const auto* c = std::get_if<CurvilinearProbe>(&p.shape)) {
        half_width = (c->radius_mm + depth) * std::sin(c->fov_deg * kPi / 360.0);
        top = -c->radius_mm * (1.0 - std::cos(c->fov_deg * kPi / 360.0));
      }
      if (const auto* f = std::get_if<PhasedProbe>(&p.shape)) half_width = depth * std::sin(f->fov_deg * kPi / 360.0);
      EXPECT_LE(double(g.centre_column) * s, half_width + 1e-9);
      EXPECT_GT(double(g.centre_column + 1) * s, half_width);
      EXPECT_GE(double(g.first_row) * s, top - 1e-9);
      EXPECT_LT(double(g.first_row - 1) * s, top);
      EXPECT_LE(double(g.first_row + g.height - 1) * s, depth + 1e-9);
      EXPECT_GT(double(g.first_row + g.height) * s, depth);
      EXPECT_TRUE(row_used.front() || p.type() == ProbeType::Curvilinear) << "the face row holds the apex or the face";
      EXPECT_TRUE(column_used[g.centre_column]);
      EXPECT_LT(ambiguous, 4 * (plane.size[0] + plane.size[1]));
    }
}

TEST(Probe, PixelsExactlyOnTheEdgesAreInside) {
  // 0.25 mm is exact in binary: rows at depth 0 and D, and the side columns, lie on the edges.
  Probe linear;
  linear.shape = LinearProbe{10.0};
  linear.depth_mm = 5.0, linear.spacing_mm = 0.25;
  const PixelMask m = linear.field_of_view();
  EXPECT_EQ(m.width(), 41);
  EXPECT_EQ(m.height(), 21);
  EXPECT_EQ(m.num_pixels(), 41 * 21);

  Probe phased;
  phased.shape = PhasedProbe{90.0, 20.0};
  phased.depth_mm = 10.0, phased.spacing_mm = 0.25;
  const auto g = phased.grid();
  EXPECT_EQ(g.first_row, 0);
  const PixelMask pm = phased.field_of_view();
  // On the 45-degree side rays |x| == y: pixels there are inside; the apex is inside too.
  EXPECT_TRUE(pm.contains(g.centre_column, 0));
  EXPECT_TRUE(pm.contains(g.centre_column + 8, 8));
  EXPECT_TRUE(pm.contains(g.centre_column - 8, 8));
  EXPECT_FALSE(pm.contains(g.centre_column + 9, 8));
  // The deepest pixel on the axis, at exactly r = D.
  EXPECT_TRUE(pm.contains(g.centre_column, 40));
  EXPECT_EQ(pm.height(), 41);
}

TEST(Probe, ConvexFieldOfViewHasTwoSpansPerRowNearTheFace) {
  Probe p = probe_preset("convex-c5-2");
  const auto g = p.grid();
  const PixelMask m = p.field_of_view();
  EXPECT_LT(g.first_row, 0);  // the fan's top corners lie behind the face centre
  // The face centre's row: the inner arc leaves a gap around the axis above it... and the row
  // through the face centre touches the arc at the axis only.
  const std::int64_t face_row = -g.first_row;
  EXPECT_EQ(m.row(face_row - 10).size(), 2u);
  EXPECT_FALSE(m.contains(g.centre_column, face_row - 1));
  EXPECT_TRUE(m.contains(g.centre_column, face_row));
  EXPECT_EQ(m.row(face_row + 10).size(), 1u);
  // Area against the analytic annular sector, to the pixel discretization.
  const double r = 49.6, d = 120.0, fov = 75.0 * kPi / 180.0;
  const double area = 0.5 * fov * ((r + d) * (r + d) - r * r);
  EXPECT_NEAR(double(m.num_pixels()) * p.spacing_mm * p.spacing_mm / area, 1.0, 0.01);
}

TEST(Probe, ImagePlaneRunsAlongLateralAndDepthWithTheAxisThroughTheCentreColumn) {
  std::mt19937_64 rng(3);
  for (int type = 0; type < 3; ++type) {
    Probe p = random_probe(type, rng);
    p.pose = random_pose(rng);
    const ImagePlane plane = p.image_plane();
    const auto g = p.grid();
    EXPECT_LT((plane.u - p.pose.lateral).norm(), 1e-15);
    EXPECT_LT((plane.v - p.pose.axis).norm(), 1e-15);
    const Vec3 on_axis = plane.pixel_centre(double(g.centre_column), double(-g.first_row));
    EXPECT_LT((on_axis - p.pose.centre).norm(), 1e-9);
    const Vec2 local = p.pixel_position(3, 5);
    const Vec3 world = plane.pixel_centre(3, 5) - p.pose.centre;
    EXPECT_NEAR(world.dot(p.pose.lateral), local.x(), 1e-9);
    EXPECT_NEAR(world.dot(p.pose.axis), local.y(), 1e-9);
  }
}

TEST(Probe, ContactFaceSharesThePoseAndTheConvexRadius) {
  Probe p = probe_preset("convex-60");
  p.pose = {Vec3(1, 2, 3), Vec3(0, 0, -1), Vec3(1, 0, 0)};
  const ProbeFace face = p.contact_face(4.0);
  EXPECT_EQ(face.radius, 60.0);
  EXPECT_NEAR(face.half_length, 60.0 * std::sin(28.0 * kPi / 180.0), 1e-12);
  EXPECT_EQ(face.half_width, 6.0);
  EXPECT_LT((face.pressed_pose().centre - p.pose.centre).norm(), 1e-12);
  EXPECT_LT((face.centre - Vec3(1, 2, 7)).norm(), 1e-12);
  EXPECT_EQ(probe_preset("linear-38").contact_face(0).radius, 0.0);
  EXPECT_EQ(probe_preset("linear-38").contact_face(0).half_length, 19.0);
}

TEST(Probe, PresetsHaveTheirPublishedSizes) {
  for (const std::string& name : probe_preset_names()) {
    const Probe p = probe_preset(name);
    EXPECT_NO_THROW(p.validate(name));
  }
  EXPECT_EQ(probe_preset("phased-p4-2").type(), ProbeType::Phased);
  EXPECT_EQ(std::get<CurvilinearProbe>(probe_preset("convex-c5-2").shape).radius_mm, 49.6);
  EXPECT_THROW(probe_preset("C9-99"), InputError);
}

std::string error_of(const std::string& json) {
  try {
    parse_probe_json(json, "p.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ProbeFile, ReadsEveryTypeAndRoundTrips) {
  const Probe linear = parse_probe_json(
      R"({"type":"linear","centre":[1,2,3],"axis":[0,0,-1],"lateral":[1,0,0],"depth_mm":50,"spacing_mm":0.2,"width_mm":40})",
      "p.json");
  EXPECT_EQ(std::get<LinearProbe>(linear.shape).width_mm, 40.0);
  const Probe convex = parse_probe_json(
      R"({"type":"curvilinear","centre":[0,0,0],"axis":[0,1,0],"lateral":[0,0,1],"depth_mm":100,"spacing_mm":0.5,"radius_mm":40,"fov_deg":60})",
      "p.json");
  EXPECT_EQ(std::get<CurvilinearProbe>(convex.shape).fov_deg, 60.0);
  const Probe preset = parse_probe_json(
      R"({"preset":"phased-p4-2","centre":[0,0,0],"axis":[0,1,0],"lateral":[0,0,1],"depth_mm":80})", "p.json");
  EXPECT_EQ(preset.depth_mm, 80.0);
  EXPECT_EQ(std::get<PhasedProbe>(preset.shape).fov_deg, 90.0);
  for (const Probe& p : {linear, convex, preset}) {
    const Probe back = parse_probe_json(probe_to_json(p), "again.json");
    EXPECT_EQ(back.image_plane().origin, p.image_plane().origin);
    EXPECT_EQ(back.field_of_view().num_pixels(), p.field_of_view().num_pixels());
  }
}

TEST(ProbeFile, BadProbesAreClearErrors) {
  const std::string pose = R"("centre":[0,0,0],"axis":[0,0,-1],"lateral":[1,0,0],"depth_mm":50,"spacing_mm":0.2)";
  const auto expect_error = [&](const std::string& body, const std::string& fragment) {
    const std::string e = error_of("{" + body + "}");
    EXPECT_NE(e.find("p.json"), std::string::npos) << body << " -> " << e;
    EXPECT_NE(e.find(fragment), std::string::npos) << body << " -> " << e;
  };
  expect_error(
      R"("type":"linear","centre":[0,0,0],"axis":[0,0,-2],"lateral":[1,0,0],"depth_mm":50,"spacing_mm":0.2,"width_mm":40)",
      "unit vectors");
  expect_error(
      R"("type":"linear","centre":[0,0,0],"axis":[0,0.6,-0.8],"lateral":[0,1,0],"depth_mm":50,"spacing_mm":0.2,"width_mm":40)",
      "orthogonal");
  expect_error(R"("type":"phased",)" + pose + R"(,"fov_deg":180)", "between 0 and 180");
  expect_error(R"("type":"curvilinear",)" + pose + R"(,"fov_deg":60,"radius_mm":-3)", "radius_mm must be a positive");
  expect_error(
      R"("type":"linear","centre":[0,0,0],"axis":[0,0,-1],"lateral":[1,0,0],"depth_mm":0,"spacing_mm":0.2,"width_mm":40)",
      "depth_mm must be a positive");
  expect_error(
      R"("type":"linear","centre":[0,0,0],"axis":[0,0,-1],"lateral":[1,0,0],"depth_mm":500,"spacing_mm":0.001,"width_mm":400)",
      "over the limit");
  expect_error(R"("type":"linear",)" + pose + R"(,"width_mm":40,"radius_mm":3)", "does not apply to a linear probe");
  expect_error(R"("type":"linear",)" + pose, "\"width_mm\" is missing");
  expect_error(R"("type":"linear",)" + pose + R"(,"width_mm":40,"colour":1)", "unknown key \"colour\"");
  expect_error(R"("type":"fan",)" + pose, "\"type\" must be");
  expect_error(R"("preset":"linear-38","type":"phased",)" + pose, "contradicts preset");
  expect_error(pose, "\"type\" or a \"preset\"");
  expect_error(
      R"("type":"linear","centre":[0,0],"axis":[0,0,-1],"lateral":[1,0,0],"depth_mm":50,"spacing_mm":0.2,"width_mm":40)",
      "\"centre\" must be an array of 3 numbers");
  EXPECT_NE(error_of("{"), "");
}

// A slice through a probe's field of view: inside it, every value and id equals the unmasked
// slice's; outside it, the probe's background and id -3, with no rest position and no sampling.
template <class MakeMesh>
void expect_masked_slice_matches(MakeMesh make_mesh) {
  const Mesh mesh = make_mesh();
  const Volume volume = testing::random_volume_over(mesh, 8);
  std::mt19937_64 rng(11);
  const std::vector<Vec3> x = testing::smooth_deformation(mesh, rng, 0.3, 0.5);
  Probe p = probe_preset("convex-c5-2");
  p.depth_mm = 14.0, p.spacing_mm = 0.1;
  std::get<CurvilinearProbe>(p.shape).fov_deg = 40.0;
  std::get<CurvilinearProbe>(p.shape).radius_mm = 8.0;
  p.pose = {Vec3(5.1, 4.9, 10.3), Vec3(0, 0.28, -0.96), Vec3(1, 0, 0)};
  const ImagePlane plane = p.image_plane();
  const PixelMask mask = p.field_of_view();
  Slicer slicer(mesh, volume);
  SliceOptions options;
  options.element_ids = options.rest_points = true;
  options.background = 7.0f;
  SliceImage full, masked;
  const SliceStats full_stats = slicer.slice(plane, x, options, full);
  options.field_of_view = &mask;
  options.outside_field_value = -5.0f;
  for (int threads : {1, 2}) {
    options.threads = threads;
    const SliceStats stats = slicer.slice(plane, x, options, masked);
    std::int64_t expected_inside = 0, outside = 0;
    for (std::int64_t j = 0; j < plane.size[1]; ++j)
      for (std::int64_t i = 0; i < plane.size[0]; ++i) {
        const std::int64_t k = j * plane.size[0] + i;
        if (mask.contains(i, j)) {
          EXPECT_EQ(masked.element_ids[k], full.element_ids[k]);
          EXPECT_EQ(masked.intensity[k], full.intensity[k]);
          expected_inside += full.element_ids[k] >= 0;
        } else {
          ++outside;
          EXPECT_EQ(masked.element_ids[k], kOutsideFieldOfView);
          EXPECT_EQ(masked.intensity[k], -5.0f);
          EXPECT_TRUE(std::isnan(masked.rest_points[3 * k]));
        }
      }
    // pixels_inside counts exactly the pixels the sampler was called for.
    EXPECT_EQ(stats.pixels_inside, expected_inside);
    EXPECT_GT(outside, 0);
    EXPECT_LT(stats.pixels_inside, full_stats.pixels_inside);
    EXPECT_GT(stats.pixels_inside, 0);
  }
}

TEST(ProbeSlice, MaskedTetSliceEqualsTheFullSliceInsideAndSkipsTheRest) {
  expect_masked_slice_matches([] { return testing::box_mesh(20, 10, 10, 1.0, Vec3::Zero(), 0.2, 5); });
}

TEST(ProbeSlice, MaskedHexahedralSliceEqualsTheFullSliceInsideAndSkipsTheRest) {
  expect_masked_slice_matches([] { return testing::hex_box_mesh(20, 10, 10, 1.0, Vec3::Zero(), 0.15, 5); });
}

TEST(ProbeSlice, AMaskOfAnotherSizeIsRefused) {
  const Mesh mesh = testing::box_mesh(2, 2, 2);
  const Volume volume = testing::random_volume_over(mesh, 4);
  Slicer slicer(mesh, volume);
  const PixelMask mask = PixelMask::full(3, 3);
  SliceOptions options;
  options.field_of_view = &mask;
  SliceImage image;
  const std::vector<Vec3> x(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  EXPECT_THROW(
      slicer.slice(testing::plane_through(Vec3(1, 1, 1), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.1, 4), x, options, image),
      InputError);
}

}  // namespace
}  // namespace warpslice
