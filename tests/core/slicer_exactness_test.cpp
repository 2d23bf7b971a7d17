// Every pixel centre inside the deformed mesh gets exactly one element that contains it; none
// outside gets one. Checked against a brute-force point-in-tet search over all elements.
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

namespace warpslice {
namespace {

using testing::box_mesh;
using testing::box_mesh_if;
using testing::plane_through;
using testing::smooth_deformation;

Volume small_volume(const Mesh& mesh) { return testing::random_volume_over(mesh, 8); }

// Precomputed inverse edge matrices of every deformed tet, for fast brute-force containment.
struct BruteForce {
  const Mesh& mesh;
  std::span<const Vec3> x;
  std::vector<Mat3> inverse;
  std::vector<Vec3> lo, hi;
  BruteForce(const Mesh& m, std::span<const Vec3> deformed) : mesh(m), x(deformed) {
    for (const auto& t : mesh.tets()) {
      Mat3 d;
      d << x[t[1]] - x[t[0]], x[t[2]] - x[t[0]], x[t[3]] - x[t[0]];
      inverse.push_back(d.inverse());
      Vec3 a = x[t[0]], b = x[t[0]];
      for (int k = 1; k < 4; ++k) a = a.cwiseMin(x[t[k]]), b = b.cwiseMax(x[t[k]]);
      lo.push_back(a), hi.push_back(b);
    }
  }
  double min_barycentric(std::size_t e, const Vec3& p) const {
    const Vec3 xi = inverse[e] * (p - x[mesh.tets()[e][0]]);
    return std::min({1.0 - xi.sum(), xi.x(), xi.y(), xi.z()});
  }
  // Largest smallest-barycentric over all elements whose box holds p (-inf if none).
  double best_containment(const Vec3& p, double slack) const {
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t e = 0; e < inverse.size(); ++e) {
      if ((p.array() < lo[e].array() - slack).any() || (p.array() > hi[e].array() + slack).any()) continue;
      best = std::max(best, min_barycentric(e, p));
    }
    return best;
  }
};

struct CoverageReport {
  std::int64_t assigned = 0;
  std::int64_t inside_unassigned_on_boundary = 0;
};

// Checks every pixel of the plane; `tolerance` is in barycentric units and in mm for the
// boundary test. Returns counts so callers can add case-specific expectations.
CoverageReport expect_exact(const Mesh& mesh, std::span<const Vec3> x, const ImagePlane& plane,
                            double tolerance = 1e-9) {
  const Volume volume = small_volume(mesh);
  Slicer slicer(mesh, volume);
  slicer.cut(plane, x);
  const auto spans = slicer.pixel_spans();
  const std::int64_t w = plane.size[0], h = plane.size[1];
  std::vector<int> count(w * h, 0);
  std::vector<std::int32_t> owner(w * h, -1);
  for (const PixelSpan& s : spans)
    for (std::int32_t i = s.begin; i < s.end; ++i) {
      ++count[s.row * w + i];
      owner[s.row * w + i] = slicer.cross_sections()[s.section].element;
    }
  const BruteForce brute(mesh, x);
  CoverageReport report;
  for (std::int64_t j = 0; j < h; ++j)
    for (std::int64_t i = 0; i < w; ++i) {
      const Vec3 p = plane.pixel_centre(double(i), double(j));
      const std::int64_t at = j * w + i;
      EXPECT_LE(count[at], 1) << "pixel (" << i << ", " << j << ") covered " << count[at] << " times";
      if (count[at] > 1) return report;
      if (count[at] == 1) {
        ++report.assigned;
        const double b = brute.min_barycentric(owner[at], p);
        EXPECT_GE(b, -tolerance) << "pixel (" << i << ", " << j << ") given element " << owner[at]
                                 << " that does not contain it";
        if (b < -tolerance) return report;
      } else if (brute.best_containment(p, tolerance) >= -tolerance) {
        // Unassigned but inside or on some element: allowed only on the mesh boundary.
        const double d = testing::distance_to_boundary(mesh, x, p);
        EXPECT_LT(d, tolerance) << "pixel (" << i << ", " << j << ") inside the mesh (" << d
                                << " from its boundary) was given no element";
        if (d >= tolerance) return report;
        ++report.inside_unassigned_on_boundary;
      }
    }
  return report;
}

std::vector<Vec3> rest(const Mesh& mesh) { return {mesh.rest_nodes().begin(), mesh.rest_nodes().end()}; }

TEST(SlicerExactness, RandomPlanesThroughRandomSmoothDeformations) {
  const Mesh mesh = box_mesh(4, 4, 4, 1.0, Vec3::Zero(), 0.2, 11);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> normal;
  std::int64_t assigned = 0;
  for (int deformation = 0; deformation < 20; ++deformation) {
    const auto x = smooth_deformation(mesh, rng, 0.12);
    for (int trial = 0; trial < 100; ++trial) {
      const Vec3 centre(4 * unit(rng), 4 * unit(rng), 4 * unit(rng));
      const Vec3 u(normal(rng), normal(rng), normal(rng)), v(normal(rng), normal(rng), normal(rng));
      const ImagePlane plane = plane_through(centre, u, v, 0.05 + 0.25 * unit(rng), 24);
      const auto report = expect_exact(mesh, x, plane, 1e-9);
      assigned += report.assigned;
      if (::testing::Test::HasFailure()) return;
    }
  }
  EXPECT_GT(assigned, 100000);  // the planes really cut the mesh
}

TEST(SlicerExactness, AxisAlignedPlanesThroughNodeLayersWithPixelsOnNodesAndEdges) {
  const Mesh mesh = box_mesh(3, 3, 3);
  const auto x = rest(mesh);
  // Pixel centres every 0.25 from a node: on nodes, on edges, on face diagonals.
  for (double z : {0.0, 1.0, 1.5, 2.0, 3.0})
    for (bool flipped : {false, true}) {
      ImagePlane p;
      p.origin = {-0.5, -0.5, z};
      p.u = flipped ? Vec3(0, 1, 0) : Vec3(1, 0, 0);
      p.v = flipped ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
      p.spacing = {0.25, 0.25};
      p.size = {17, 17};
      const auto report = expect_exact(mesh, x, p);
      // Pixels strictly inside the 3 x 3 square: (i, j) with -0.5 + 0.25 i in (0, 3), 11 x 11 of them.
      EXPECT_GE(report.assigned, 11 * 11) << "z = " << z << (flipped ? " flipped" : "");
    }
  for (int axis = 0; axis < 2; ++axis) {
    ImagePlane p;
    p.origin = axis == 0 ? Vec3(1.0, -0.5, -0.5) : Vec3(-0.5, 2.0, -0.5);
    p.u = axis == 0 ? Vec3(0, 1, 0) : Vec3(0, 0, 1);
    p.v = axis == 0 ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
    p.spacing = {0.25, 0.25};
    p.size = {17, 17};
    EXPECT_GE(expect_exact(mesh, x, p).assigned, 11 * 11);
  }
}

TEST(SlicerExactness, PlanesAlongKuhnDiagonalsContainEdgesAndFaces) {
  const Mesh mesh = box_mesh(3, 3, 3);
  const auto x = rest(mesh);
  const double s = std::sqrt(2.0);
  // x = y contains every cube's main diagonal and the faces around it.
  ImagePlane p;
  p.origin = {0, 0, -0.5};
  p.u = Vec3(1, 1, 0) / s;
  p.v = {0, 0, 1};
  p.spacing = {0.25 * s, 0.25};
  p.size = {13, 17};
  EXPECT_GT(expect_exact(mesh, x, p, 1e-9).assigned, 100);
  // x = z, and a plane through three nodes in general position.
  p.u = Vec3(1, 0, 1) / s;
  p.v = {0, 1, 0};
  p.origin = {0, -0.5, 0};
  EXPECT_GT(expect_exact(mesh, x, p, 1e-9).assigned, 100);
  const Vec3 a = x[5], b = x[30], c = x[47];
  p = plane_through(a, b - a, c - a, 0.1, 40);
  p.origin = a - 10 * 0.1 * (p.u + p.v);
  EXPECT_GT(expect_exact(mesh, x, p, 1e-9).assigned, 100);
}

TEST(SlicerExactness, PlanesThroughNodesOfJitteredMesh) {
  const Mesh mesh = box_mesh(4, 4, 4, 1.0, Vec3::Zero(), 0.25, 5);
  const auto x = rest(mesh);
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<std::int32_t> pick(0, static_cast<std::int32_t>(mesh.num_nodes()) - 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 a = x[pick(rng)], b = x[pick(rng)], c = x[pick(rng)];
    if ((b - a).cross(c - a).norm() < 1e-3) continue;
    ImagePlane p = plane_through(a, b - a, c - a, 0.1, 32);
    p.origin = a - 16 * 0.1 * (p.u + p.v);  // pixel (16, 16) sits exactly on node a
    expect_exact(mesh, x, p, 1e-9);
    if (HasFailure()) return;
  }
}

TEST(SlicerExactness, SliverAndNeedleElements) {
  // Flattening the box 1000x along z makes every tet a sliver; stretching makes needles.
  const Mesh mesh = box_mesh(4, 4, 4, 1.0, Vec3::Zero(), 0.2, 3);
  for (const Vec3& scale : {Vec3(1, 1, 1e-3), Vec3(1, 1e-3, 1e-3)}) {
    std::vector<Vec3> x;
    for (const Vec3& X : mesh.rest_nodes()) x.push_back(X.cwiseProduct(scale));
    std::mt19937_64 rng(4);
    std::normal_distribution<double> normal;
    for (int trial = 0; trial < 40; ++trial) {
      const Vec3 centre = Vec3(2, 2, 2).cwiseProduct(scale);
      const ImagePlane p = plane_through(centre, Vec3(normal(rng), normal(rng), normal(rng)),
                                         Vec3(normal(rng), normal(rng), normal(rng)), 0.15, 32);
      expect_exact(mesh, x, p, 1e-6);
      if (HasFailure()) return;
    }
  }
}

TEST(SlicerExactness, ElementsMuchSmallerAndMuchLargerThanPixels) {
  const Mesh fine = box_mesh(16, 16, 16, 0.01);
  EXPECT_GT(expect_exact(fine, rest(fine),
                         plane_through(Vec3(0.08, 0.08, 0.081), Vec3(1, 0.2, 0.1), Vec3(0, 1, 0.3), 0.04, 6), 1e-9)
                .assigned,
            0);
  const Mesh coarse = box_mesh(1, 1, 1, 10.0);
  const auto report = expect_exact(coarse, rest(coarse),
                                   plane_through(Vec3(5, 5, 5.1), Vec3(1, 0.3, 0.2), Vec3(-0.2, 1, 0.4), 0.1, 64));
  EXPECT_EQ(report.assigned, 64 * 64);
}

TEST(SlicerExactness, PlaneCuttingAUShapeInTwoPieces) {
  // A U: the middle column of cubes is missing above z = 1.
  const Mesh mesh =
      box_mesh_if(3, 1, 3, 1.0, Vec3::Zero(), 0.0, 1, [](int i, int, int k) { return !(i == 1 && k >= 1); });
  ImagePlane p;
  p.origin = {-0.45, -0.45, 2.2};
  p.u = {1, 0, 0};
  p.v = {0, 1, 0};
  p.spacing = {0.1, 0.1};
  p.size = {40, 20};
  const Volume volume = small_volume(mesh);
  Slicer slicer(mesh, volume);
  SliceImage image;
  SliceOptions options;
  options.element_ids = true;
  slicer.slice(p, rest(mesh), options, image);
  int left = 0, right = 0;
  for (std::int64_t j = 0; j < 20; ++j)
    for (std::int64_t i = 0; i < 40; ++i)
      if (image.element_ids[j * 40 + i] >= 0) (i < 20 ? left : right)++;
  EXPECT_GT(left, 0);
  EXPECT_GT(right, 0);
  expect_exact(mesh, rest(mesh), p);
  // Two disjoint blocks, one far from the other.
  const Mesh a = box_mesh(2, 2, 2);
  std::vector<Vec3> nodes(a.rest_nodes().begin(), a.rest_nodes().end());
  std::vector<Mesh::Tet> tets(a.tets().begin(), a.tets().end());
  const auto offset = static_cast<std::int32_t>(nodes.size());
  for (const Vec3& X : a.rest_nodes()) nodes.push_back(X + Vec3(5, 0, 0));
  for (auto t : a.tets()) tets.push_back({t[0] + offset, t[1] + offset, t[2] + offset, t[3] + offset});
  const Mesh two(nodes, tets);
  p.origin = {-0.45, -0.45, 1.3};
  p.size = {80, 30};
  const auto report = expect_exact(two, rest(two), p);
  EXPECT_GT(report.assigned, 2 * 15 * 15);
}

TEST(SlicerExactness, PlaneMissingTheMeshGivesAnEmptyImage) {
  const Mesh mesh = box_mesh(2, 2, 2);
  const Volume volume = small_volume(mesh);
  Slicer slicer(mesh, volume);
  SliceImage image;
  SliceOptions options;
  options.element_ids = true;
  options.rest_points = true;
  options.background = -3.0f;
  const auto stats =
      slicer.slice(plane_through(Vec3(0, 0, 5), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.1, 16), rest(mesh), options, image);
  EXPECT_EQ(stats.cut_elements, 0);
  EXPECT_EQ(stats.pixels_inside, 0);
  for (float v : image.intensity) EXPECT_EQ(v, -3.0f);
  for (auto id : image.element_ids) EXPECT_EQ(id, -1);
  for (double r : image.rest_points) EXPECT_TRUE(std::isnan(r));
}

// An image of intensities only clears just the pixels beyond its rows' spans, after sampling
// them; a reused image must still come out as a fresh one with element ids and rest points
// asked for (which clears every row first): holes in the rows, pixels past the mesh and the
// previous frame's values included.
TEST(SlicerExactness, IntensityOnlyImagesMatchTheFullyClearedPath) {
  // Cubes missing in a cross pattern leave holes inside rows.
  const Mesh mesh =
      box_mesh_if(6, 6, 6, 1.0, Vec3::Zero(), 0.15, 5, [](int i, int j, int) { return i != 2 && j != 3; });
  std::mt19937_64 rng(4);
  const auto x = smooth_deformation(mesh, rng, 0.08);
  const Volume volume = small_volume(mesh);
  Slicer slicer(mesh, volume);
  const ImagePlane full =
      plane_through(Vec3(3, 3, 3), Vec3(1, 0.1, 0.2).normalized(), Vec3(-0.1, 1, 0).normalized(), 0.03, 180);
  const ImagePlane partial =
      plane_through(Vec3(5.5, 4.0, 2.5), Vec3(1, 0.1, 0.2).normalized(), Vec3(-0.1, 1, 0).normalized(), 0.04, 200);
  SliceOptions plain;
  plain.background = -7.0f;
  for (const int threads : {1, 2}) {
    plain.threads = threads;
    SliceOptions full_path = plain;
    full_path.element_ids = true;
    full_path.rest_points = true;
    SliceImage reused, reference;
    slicer.slice(full, x, plain, reused);  // leaves values everywhere the next frame must replace
    const SliceStats stats = slicer.slice(partial, x, plain, reused);
    slicer.slice(partial, x, full_path, reference);
    ASSERT_GT(stats.pixels_inside, 1000);
    std::int64_t background = 0;
    for (float v : reference.intensity) background += v == -7.0f;
    ASSERT_GT(background, 1000) << "the plane must leave the mesh and cross its holes";
    EXPECT_EQ(0, std::memcmp(reused.intensity.data(), reference.intensity.data(), 4 * reference.intensity.size()))
        << threads << " threads";
  }
}

TEST(SlicerExactness, InvertedElementsAreFlaggedNotFatal) {
  const Mesh mesh = box_mesh(3, 3, 3);
  auto x = rest(mesh);
  // Push the interior node (1,1,1) far through its neighbours.
  const std::int32_t centre = 1 + 4 * (1 + 4 * 1);
  x[centre] += Vec3(1.7, 0.4, 0.3);
  const Volume volume = small_volume(mesh);
  Slicer slicer(mesh, volume);
  SliceImage image;
  const auto stats = slicer.slice(plane_through(Vec3(1.5, 1.5, 1.1), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.05, 64), x,
                                  SliceOptions{}, image);
  EXPECT_GT(stats.inverted_elements, 0);
  EXPECT_FALSE(stats.first_inverted.empty());
  EXPECT_GT(stats.pixels_inside, 0);
}

TEST(SlicerExactness, NonFiniteNodeOnThePlaneIsAnError) {
  const Mesh mesh = box_mesh(2, 2, 2);
  auto x = rest(mesh);
  x[13].z() = std::numeric_limits<double>::quiet_NaN();  // the centre node (1,1,1)
  const Volume volume = small_volume(mesh);
  Slicer slicer(mesh, volume);
  EXPECT_THROW(slicer.cut(plane_through(Vec3(1, 1, 1.2), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.1, 8), x), InputError);
  EXPECT_THROW(slicer.cut(plane_through(Vec3(1, 1, 1.2), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.1, 8),
                          std::span<const Vec3>(x.data(), 5)),
               InputError);
  // Every node bad: no element is visited, and the frame is refused rather than left empty; so is a
  // bad boundary node far from the plane.
  std::vector<Vec3> all_bad(mesh.num_nodes(), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_THROW(slicer.cut(plane_through(Vec3(1, 1, 1.2), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.1, 8), all_bad), InputError);
  auto far_bad = rest(mesh);
  far_bad[0].x() = std::numeric_limits<double>::infinity();  // node (0, 0, 0), on the boundary
  EXPECT_THROW(slicer.cut(plane_through(Vec3(1, 1, 1.8), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.1, 8), far_bad), InputError);
}

TEST(Slicer, ImageIsIdenticalForAnyThreadCount) {
  const Mesh mesh = box_mesh(6, 6, 6, 1.0, Vec3::Zero(), 0.2, 8);
  std::mt19937_64 rng(1);
  const auto x = smooth_deformation(mesh, rng, 0.1);
  const Volume volume = small_volume(mesh);
  Slicer slicer(mesh, volume);
  const ImagePlane p = plane_through(Vec3(3, 3, 3), Vec3(1, 0.2, 0.3), Vec3(0.1, 1, -0.4), 0.02, 300);
  SliceOptions options;
  options.element_ids = true;
  options.rest_points = true;
  SliceImage reference;
  options.threads = 1;
  slicer.slice(p, x, options, reference);
  for (int threads : {2, 3, 7}) {
    SliceImage image;
    options.threads = threads;
    slicer.slice(p, x, options, image);
    EXPECT_EQ(0, std::memcmp(image.intensity.data(), reference.intensity.data(), 4 * reference.intensity.size()));
    EXPECT_EQ(image.element_ids, reference.element_ids);
    EXPECT_EQ(0, std::memcmp(image.rest_points.data(), reference.rest_points.data(), 8 * reference.rest_points.size()));
  }
}

// Large enough that the cut builds its cross-sections on several threads (over a thousand
// walked elements): the sections, their spans, the statistics and every image must come out as
// on one thread. Tets with an inverted corner and two volumes on different grids (so the further
// maps are built in parallel too), hexahedra, and a plane through a layer of nodes of an
// undeformed box, where most walked tets touch the plane with a face only and leave empty
// slots for the compaction to drop.
TEST(Slicer, ParallelCutIsIdenticalForAnyThreadCount) {
  struct Case {
    const char* name;
    Mesh mesh;
    std::vector<Vec3> x;
    ImagePlane plane;
  };
  std::vector<Case> cases;
  const Vec3 u = Vec3(1, 0.3, 0.2).normalized(), v = Vec3(-0.3, 1, 0).normalized();
  {
    Mesh mesh = box_mesh(24, 24, 24, 0.5, Vec3::Zero(), 0.1, 3);
    std::mt19937_64 rng(2);
    auto x = smooth_deformation(mesh, rng, 0.05);
    x[12 + 25 * (12 + 25 * 12)] += Vec3(0.9, 0.2, 0.1);  // the centre node, pushed through its neighbours
    cases.push_back({"tets, inverted", std::move(mesh), std::move(x), plane_through(Vec3(6, 6, 6), u, v, 0.03, 420)});
  }
  {
    Mesh mesh = structured_hex_mesh({44, 44, 44}, Vec3::Constant(12.0 / 44), Vec3::Zero());
    std::mt19937_64 rng(2);
    auto x = smooth_deformation(mesh, rng, 0.05);
    cases.push_back({"hexahedra", std::move(mesh), std::move(x), plane_through(Vec3(6, 6, 6), u, v, 0.03, 420)});
  }
  {
    Mesh mesh = box_mesh(24, 24, 24, 0.5);
    auto x = rest(mesh);
    cases.push_back({"tets, plane through nodes", std::move(mesh), std::move(x),
                     plane_through(Vec3(6.01, 5.99, 6.0), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.03, 420)});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Volume volume = small_volume(c.mesh);
    const Volume coarser = testing::random_volume_over(c.mesh, 5, 11);  // another grid frame
    Slicer slicer(c.mesh, {&volume, &coarser});
    SliceOptions options;
    options.element_ids = true;
    options.rest_points = true;
    options.threads = 1;
    SliceImage reference;
    slicer.slice(c.plane, c.x, options, reference);
    const std::vector<CrossSection> sections(slicer.cross_sections().begin(), slicer.cross_sections().end());
    const std::vector<PixelSpan> spans = slicer.pixel_spans();
    const SliceStats stats = slicer.stats();
    // Over the 1024 walked elements that one thread takes at a time.
    ASSERT_GT(stats.visited_elements, 2048) << "the cut must be large enough to run on several threads";
    ASSERT_GT(sections.size(), 1000u);
    if (std::string(c.name) == "tets, inverted") {
      EXPECT_GT(stats.inverted_elements, 0);
    }
    if (std::string(c.name) == "tets, plane through nodes") {
      EXPECT_GT(stats.visited_elements, static_cast<std::int64_t>(sections.size()) + 500) << "empty slots to drop";
    }
    for (int threads : {2, 3, 7}) {
      SCOPED_TRACE(::testing::Message() << threads << " threads");
      options.threads = threads;
      SliceImage image;
      slicer.slice(c.plane, c.x, options, image);
      ASSERT_EQ(slicer.cross_sections().size(), sections.size());
      for (std::size_t k = 0; k < sections.size(); ++k) {
        const CrossSection& a = sections[k];
        const CrossSection& b = slicer.cross_sections()[k];
        ASSERT_EQ(a.element, b.element);
        ASSERT_EQ(a.num_vertices, b.num_vertices);
        for (int n = 0; n < a.num_vertices; ++n) ASSERT_EQ(a.vertices[n], b.vertices[n]);
        ASSERT_EQ(a.index_at_origin, b.index_at_origin);
        ASSERT_EQ(a.index_per_i, b.index_per_i);
        ASSERT_EQ(a.index_per_j, b.index_per_j);
      }
      const std::vector<PixelSpan> now = slicer.pixel_spans();
      ASSERT_EQ(now.size(), spans.size());
      for (std::size_t k = 0; k < spans.size(); ++k) {
        ASSERT_EQ(now[k].row, spans[k].row);
        ASSERT_EQ(now[k].begin, spans[k].begin);
        ASSERT_EQ(now[k].end, spans[k].end);
        ASSERT_EQ(now[k].section, spans[k].section);
      }
      EXPECT_EQ(slicer.stats().inverted_elements, stats.inverted_elements);
      EXPECT_EQ(slicer.stats().first_inverted, stats.first_inverted);
      EXPECT_EQ(slicer.stats().visited_elements, stats.visited_elements);
      EXPECT_EQ(slicer.stats().section_rows, stats.section_rows);
      EXPECT_EQ(slicer.stats().pixels_inside, stats.pixels_inside);
      EXPECT_EQ(0, std::memcmp(image.intensity.data(), reference.intensity.data(), 4 * reference.intensity.size()));
      ASSERT_EQ(image.further_intensities.size(), 1u);
      EXPECT_EQ(0, std::memcmp(image.further_intensities[0].data(), reference.further_intensities[0].data(),
                               4 * reference.further_intensities[0].size()));
      EXPECT_EQ(image.element_ids, reference.element_ids);
      EXPECT_EQ(0,
                std::memcmp(image.rest_points.data(), reference.rest_points.data(), 8 * reference.rest_points.size()));
    }
  }
}

TEST(Slicer, RejectsInvalidPlanes) {
  const Mesh mesh = box_mesh(1, 1, 1);
  const Volume volume = small_volume(mesh);
  Slicer slicer(mesh, volume);
  ImagePlane p;
  p.v = {0.1, 1, 0};
  EXPECT_THROW(slicer.cut(p, rest(mesh)), InputError);
  p.v = {0, 1, 0};
  p.size = {100000, 100000};
  EXPECT_THROW(slicer.cut(p, rest(mesh)), InputError);
}

}  // namespace
}  // namespace warpslice
