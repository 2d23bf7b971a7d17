// Hexahedra and 10-node tets through the slicer. Hexahedra are cut by their corners and every
// pixel is mapped back by Newton on the trilinear map; checked against a brute-force inverse map
// over all elements. 10-node tets are cut by their corner tets (the paper's rule), optionally
// mapped back through the curved element.
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/slicer.hpp"
#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/elements/tet10.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

namespace warpslice {
namespace {

Volume volume_over(const Mesh& mesh) { return testing::random_volume_over(mesh, 9); }

template <class Element>
ElementNodes<Element> gather(const Mesh& mesh, std::span<const Vec3> x, std::size_t e) {
  ElementNodes<Element> nodes;
  const auto ids = mesh.element_nodes(e);
  for (int k = 0; k < Element::kNumNodes; ++k) nodes[k] = x[ids[k]];
  return nodes;
}

bool on_boundary(const Mesh& mesh, std::int32_t e) {
  for (int f = 0; f < mesh.faces_per_element(std::size_t(e)); ++f)
    if (mesh.face_neighbor(e, f) < 0) return true;
  return false;
}

struct Comparison {
  std::int64_t inside = 0, missed_on_boundary = 0;
};

// Every pixel the slicer assigns must lie in that element by a brute-force inverse map (with
// the bracketing fallback, from the centroid), at the same rest position; a pixel it leaves
// outside may lie in an element only in a boundary element (for 10-node tets: the corner section
// against the curved boundary face; hexahedra search the hull there); none may be unresolved.
template <class Element>
Comparison compare_with_brute_force(const Mesh& mesh, std::span<const Vec3> x, const ImagePlane& plane,
                                    const SliceOptions& base, SliceStats* stats_out = nullptr) {
  const Volume volume = volume_over(mesh);
  Slicer slicer(mesh, volume);
  SliceOptions options = base;
  options.element_ids = options.rest_points = true;
  SliceImage image;
  const SliceStats stats = slicer.slice(plane, x, options, image);
  if (stats_out) *stats_out = stats;
  EXPECT_EQ(stats.unresolved_pixels, 0);
  std::vector<ElementNodes<Element>> deformed, rest;
  for (std::size_t e = 0; e < mesh.num_elements(); ++e)
    deformed.push_back(gather<Element>(mesh, x, e)), rest.push_back(gather<Element>(mesh, mesh.rest_nodes(), e));
  Comparison c;
  const std::int64_t w = plane.size[0];
  for (std::int64_t j = 0; j < plane.size[1]; ++j)
    for (std::int64_t i = 0; i < w; ++i) {
      const Vec3 p = plane.pixel_centre(double(i), double(j));
      const std::int32_t id = image.element_ids[j * w + i];
      if (id >= 0) {
        ++c.inside;
        const InverseMapResult r = inverse_map<Element>(deformed[id], p, Element::centroid());
        EXPECT_TRUE(r.converged && Element::contains(r.xi, 1e-8))
            << "pixel (" << i << ", " << j << ") given element " << id << " that does not hold it";
        if (!r.converged) return c;
        const Vec3 expected = map_point<Element>(rest[id], r.xi);
        const Vec3 got = Eigen::Map<const Vec3>(&image.rest_points[3 * (j * w + i)]);
        EXPECT_LT((got - expected).norm(), 1e-9) << "pixel (" << i << ", " << j << ")";
        continue;
      }
      for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
        const InverseMapResult r = inverse_map<Element>(deformed[e], p, Element::centroid());
        if (!r.converged || !Element::contains(r.xi, -1e-9)) continue;  // strictly inside only
        EXPECT_TRUE(on_boundary(mesh, static_cast<std::int32_t>(e)))
            << "pixel (" << i << ", " << j << ") inside interior element " << e << " was left outside";
        ++c.missed_on_boundary;
        break;
      }
    }
  return c;
}

TEST(SlicerHexahedra, RandomPlanesThroughMildAndStrongDeformationsMatchTheBruteForceInverseMap) {
  const Mesh mesh = testing::hex_box_mesh(4, 4, 4, 1.0, Vec3::Zero(), 0.15, 3);
  std::mt19937_64 rng(41);
  std::normal_distribution<double> normal;
  for (double amplitude : {0.05, 0.2}) {
    std::int64_t inside = 0, missed = 0, iterations = 0, reassigned = 0, pixels = 0;
    int worst = 0;
    for (int trial = 0; trial < 6; ++trial) {
      const std::vector<Vec3> x = testing::smooth_deformation(mesh, rng, amplitude, 1.2);
      const Vec3 u(normal(rng), normal(rng), normal(rng)), v(normal(rng), normal(rng), normal(rng));
      const ImagePlane plane = testing::plane_through(
          Vec3(2.0, 2.0, 2.0) + 0.5 * Vec3(normal(rng), normal(rng), normal(rng)), u, v, 0.09, 64);
      SliceStats stats;
      const Comparison c = compare_with_brute_force<Hex8>(mesh, x, plane, {}, &stats);
      inside += c.inside, missed += c.missed_on_boundary, iterations += stats.newton_iterations;
      reassigned += stats.reassigned_pixels, pixels += stats.pixels_inside;
      worst = std::max(worst, stats.max_newton_iterations);
    }
    EXPECT_GT(inside, 5000);
    EXPECT_EQ(missed, 0) << "the hulls of cells with curved boundary faces hold every pixel";
    std::cout << "hexahedra, deformation amplitude " << amplitude << " of the cell: " << inside << " pixels, Newton "
              << double(iterations) / double(std::max<std::int64_t>(pixels, 1)) << " iterations per pixel (max "
              << worst << "), " << reassigned << " moved to a neighbour or outside, " << missed
              << " inside a curved boundary face but outside its corner section\n";
  }
}

TEST(SlicerHexahedra, UndeformedGridWithPixelsOnNodesEdgesAndFacesIsCoveredExactlyOnce) {
  const Mesh mesh = structured_hex_mesh({3, 3, 3}, Vec3::Constant(1.0), Vec3::Zero());
  const std::vector<Vec3> x(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  const Volume volume = volume_over(mesh);
  Slicer slicer(mesh, volume);
  SliceOptions options;
  options.element_ids = options.rest_points = true;
  for (double z : {0.0, 1.0, 1.5, 3.0}) {  // boundary face, node layer, mid-layer, top face
    ImagePlane plane;
    plane.origin = Vec3(0.0, 0.0, z);
    plane.u = Vec3::UnitX(), plane.v = Vec3::UnitY();
    plane.spacing = {0.25, 0.25};
    // Pixel centres on every node, edge and face of the layer; the far sides x = 3 and y = 3 are
    // left out, where the half-open tie rule gives the pixel to no element.
    plane.size = {12, 12};
    SliceImage image;
    const SliceStats stats = slicer.slice(plane, x, options, image);
    EXPECT_EQ(stats.unresolved_pixels, 0) << "z = " << z;
    for (std::int64_t k = 0; k < 12 * 12; ++k) {
      ASSERT_GE(image.element_ids[k], 0) << "z = " << z << ", pixel " << k;
      const Vec3 p = plane.pixel_centre(double(k % 12), double(k / 12));
      EXPECT_LT((Eigen::Map<const Vec3>(&image.rest_points[3 * k]) - p).norm(), 1e-12);
    }
  }
}

TEST(SlicerHexahedra, AffineDeformationMapsEveryPixelToItsAffinePreimage) {
  const Mesh mesh = testing::hex_box_mesh(3, 4, 3, 1.0, Vec3::Zero(), 0.2, 5);
  Eigen::Matrix3d a;
  a << 1.1, 0.2, -0.1, 0.05, 0.9, 0.15, -0.1, 0.1, 1.2;
  const Vec3 b(0.3, -0.2, 0.1);
  std::vector<Vec3> x;
  for (const Vec3& X : mesh.rest_nodes()) x.push_back(a * X + b);
  const ImagePlane plane =
      testing::plane_through(a * Vec3(1.5, 2.0, 1.5) + b, Vec3(1, 0.3, 0.2), Vec3(-0.2, 0.1, 1), 0.07, 60);
  const Volume volume = volume_over(mesh);
  Slicer slicer(mesh, volume);
  SliceOptions options;
  options.element_ids = options.rest_points = true;
  SliceImage image;
  slicer.slice(plane, x, options, image);
  std::int64_t checked = 0;
  for (std::int64_t k = 0; k < 60 * 60; ++k) {
    if (image.element_ids[k] < 0) continue;
    const Vec3 p = plane.pixel_centre(double(k % 60), double(k / 60));
    EXPECT_LT((Eigen::Map<const Vec3>(&image.rest_points[3 * k]) - a.inverse() * (p - b)).norm(), 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST(SlicerTet10, CornerRuleEqualsTheCornerTetMeshAndQuadraticUndeformingMatchesTheCurvedElement) {
  const Mesh linear = testing::box_mesh(3, 3, 3, 1.0, Vec3::Zero(), 0.15, 7);
  const Mesh quadratic = quadratic_tet_mesh(linear);
  std::mt19937_64 rng(43);
  const std::vector<Vec3> x10 = testing::smooth_deformation(quadratic, rng, 0.12, 1.2);
  const std::vector<Vec3> x4(x10.begin(), x10.begin() + static_cast<std::ptrdiff_t>(linear.num_nodes()));
  const ImagePlane plane = testing::plane_through(Vec3(1.5, 1.4, 1.6), Vec3(1, 0.2, 0.1), Vec3(0.1, 0.3, 1), 0.05, 60);
  const Volume volume = volume_over(linear);
  SliceOptions options;
  options.element_ids = options.rest_points = true;
  SliceImage by_corners, corner_mesh;
  Slicer(quadratic, volume).slice(plane, x10, options, by_corners);
  Slicer(linear, volume).slice(plane, x4, options, corner_mesh);
  EXPECT_EQ(by_corners.intensity, corner_mesh.intensity);
  EXPECT_EQ(by_corners.element_ids, corner_mesh.element_ids);

  SliceOptions curved = options;
  curved.quadratic_undeforming = true;
  SliceStats stats;
  const Comparison c = compare_with_brute_force<Tet10>(quadratic, x10, plane, curved, &stats);
  EXPECT_GT(c.inside, 1000);
  // How far the corner rule's rest points are from the curved element's.
  SliceImage exact;
  Slicer(quadratic, volume).slice(plane, x10, curved, exact);
  double worst = 0.0, sum = 0.0;
  std::int64_t both = 0;
  for (std::size_t k = 0; k < exact.element_ids.size(); ++k)
    if (exact.element_ids[k] >= 0 && by_corners.element_ids[k] >= 0) {
      const double d =
          (Eigen::Map<const Vec3>(&exact.rest_points[3 * k]) - Eigen::Map<const Vec3>(&by_corners.rest_points[3 * k]))
              .norm();
      worst = std::max(worst, d), sum += d, ++both;
    }
  std::cout << "10-node tets, amplitude 0.12 of the cell: corner rule vs curved element: rest points differ by "
            << sum / double(both) << " mean, " << worst << " max (cell size 1); Newton "
            << double(stats.newton_iterations) / double(stats.pixels_inside) << " iterations per pixel\n";
  EXPECT_GT(worst, 1e-4);  // the two rules really differ on a curved mesh
}

// The map tolerance: against a slice at the tightest tolerance, every pixel's rest position
// is within the tolerance asked for, and a looser one takes fewer Newton steps.
template <class Element>
void expect_rest_points_within_the_map_tolerance(const Mesh& mesh, std::span<const Vec3> x, const ImagePlane& plane,
                                                 SliceOptions options) {
  const Volume volume = volume_over(mesh);
  Slicer slicer(mesh, volume);
  options.element_ids = options.rest_points = true;
  options.map_tolerance_mm = kMinMapTolerance;
  SliceImage reference;
  const std::int64_t reference_iterations = slicer.slice(plane, x, options, reference).newton_iterations;
  std::int64_t previous = reference_iterations;
  for (const double tolerance : {1e-9, 1e-6, 1e-4, 1e-2}) {
    options.map_tolerance_mm = tolerance;
    SliceImage image;
    const SliceStats stats = slicer.slice(plane, x, options, image);
    EXPECT_EQ(stats.unresolved_pixels, 0);
    double worst = 0.0;
    std::int64_t both = 0;
    for (std::size_t k = 0; k < image.element_ids.size(); ++k) {
      if (image.element_ids[k] < 0 || reference.element_ids[k] < 0) continue;
      worst = std::max(worst, (Eigen::Map<const Vec3>(&image.rest_points[3 * k]) -
                               Eigen::Map<const Vec3>(&reference.rest_points[3 * k]))
                                  .norm());
      ++both;
    }
    EXPECT_GT(both, 1000);
    EXPECT_LE(worst, tolerance) << "tolerance " << tolerance;
    EXPECT_LE(stats.newton_iterations, previous) << "tolerance " << tolerance;
    std::cout << "map tolerance " << tolerance << " mm: worst rest-position error " << worst << " mm, Newton "
              << double(stats.newton_iterations) / double(stats.pixels_inside) << " steps per pixel\n";
    previous = stats.newton_iterations;
  }
  EXPECT_LT(previous, reference_iterations / 2) << "a loose tolerance should skip most Newton steps";
}

TEST(SlicerMapTolerance, HexahedraRestPointsStayWithinTheToleranceAndLooserIsCheaper) {
  const Mesh mesh = testing::hex_box_mesh(4, 4, 4, 1.0, Vec3::Zero(), 0.15, 3);
  std::mt19937_64 rng(17);
  const std::vector<Vec3> x = testing::smooth_deformation(mesh, rng, 0.2, 1.2);
  const ImagePlane plane =
      testing::plane_through(Vec3(2.0, 2.1, 1.9), Vec3(1, 0.2, 0.3), Vec3(-0.1, 1, 0.2), 0.03, 120);
  expect_rest_points_within_the_map_tolerance<Hex8>(mesh, x, plane, {});
}

TEST(SlicerMapTolerance, CurvedTet10RestPointsStayWithinTheToleranceAndLooserIsCheaper) {
  const Mesh quadratic = quadratic_tet_mesh(testing::box_mesh(3, 3, 3, 1.0, Vec3::Zero(), 0.15, 7));
  std::mt19937_64 rng(43);
  const std::vector<Vec3> x = testing::smooth_deformation(quadratic, rng, 0.12, 1.2);
  const ImagePlane plane =
      testing::plane_through(Vec3(1.5, 1.4, 1.6), Vec3(1, 0.2, 0.1), Vec3(0.1, 0.3, 1), 0.025, 120);
  SliceOptions options;
  options.quadratic_undeforming = true;
  expect_rest_points_within_the_map_tolerance<Tet10>(quadratic, x, plane, options);
}

TEST(SlicerMapTolerance, OutOfRangeTolerancesAreRefused) {
  const Mesh mesh = testing::hex_box_mesh(2, 2, 2);
  const std::vector<Vec3> x(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  const Volume volume = volume_over(mesh);
  Slicer slicer(mesh, volume);
  const ImagePlane plane = testing::plane_through(Vec3(1, 1, 1), Vec3::UnitX(), Vec3::UnitY(), 0.1, 10);
  for (const double bad : {0.0, -1e-9, 1e-13, 2.0, std::nan(""), double(INFINITY)}) {
    SliceOptions options;
    options.map_tolerance_mm = bad;
    SliceImage image;
    testing::expect_error_mentions([&] { slicer.slice(plane, x, options, image); }, {"map tolerance", "[1e-12, 1] mm"});
  }
}

// The hard cases of DESIGN.md for hexahedra and for 10-node tets mapped through the curved
// element (linear tets, and 10-node tets by their corners, which give the same image as their
// corner tets: slicer_exactness_test.cpp and the test above).
struct HexahedraCase {
  using Element = Hex8;
  static Mesh box(int nx, int ny, int nz, double h, double jitter,
                  const std::function<bool(int, int, int)>& keep = {}) {
    return testing::jittered(structured_hex_mesh({nx, ny, nz}, Vec3::Constant(h), Vec3::Zero(), keep), jitter * h, 5);
  }
  static SliceOptions options() { return {}; }
};
struct CurvedTet10Case {
  using Element = Tet10;
  static Mesh box(int nx, int ny, int nz, double h, double jitter,
                  const std::function<bool(int, int, int)>& keep = {}) {
    return quadratic_tet_mesh(
        testing::jittered(structured_tet_mesh({nx, ny, nz}, Vec3::Constant(h), Vec3::Zero(), keep), jitter * h, 5));
  }
  static SliceOptions options() {
    SliceOptions o;
    o.quadratic_undeforming = true;
    return o;
  }
};

template <class Case>
class SlicerHardCases : public ::testing::Test {};
using HardCaseTypes = ::testing::Types<HexahedraCase, CurvedTet10Case>;
TYPED_TEST_SUITE(SlicerHardCases, HardCaseTypes);

TYPED_TEST(SlicerHardCases, ElementsMuchSmallerAndMuchLargerThanPixels) {
  using Element = typename TypeParam::Element;
  const Mesh fine = TypeParam::box(8, 8, 8, 0.01, 0.1);
  const std::vector<Vec3> xf(fine.rest_nodes().begin(), fine.rest_nodes().end());
  EXPECT_GT(compare_with_brute_force<Element>(
                fine, xf, testing::plane_through(Vec3(0.04, 0.04, 0.041), Vec3(1, 0.2, 0.1), Vec3(0, 1, 0.3), 0.02, 6),
                TypeParam::options())
                .inside,
            0);
  const Mesh coarse = TypeParam::box(1, 1, 1, 10.0, 0.0);
  const std::vector<Vec3> xc(coarse.rest_nodes().begin(), coarse.rest_nodes().end());
  const Comparison c = compare_with_brute_force<Element>(
      coarse, xc, testing::plane_through(Vec3(5, 5, 5.1), Vec3(1, 0.3, 0.2), Vec3(-0.2, 1, 0.4), 0.1, 64),
      TypeParam::options());
  EXPECT_EQ(c.inside, 64 * 64);
}

TYPED_TEST(SlicerHardCases, PlaneCuttingAUShapeInTwoPieces) {
  using Element = typename TypeParam::Element;
  // A U: the middle column of cells is missing above z = 1.
  const Mesh mesh = TypeParam::box(3, 1, 3, 1.0, 0.1, [](int i, int, int k) { return !(i == 1 && k >= 1); });
  std::mt19937_64 rng(17);
  const std::vector<Vec3> x = testing::smooth_deformation(mesh, rng, 0.05, 1.5);
  const ImagePlane plane = testing::plane_through(Vec3(1.5, 0.5, 2.2), Vec3(1, 0, 0.05), Vec3(0, 1, 0), 0.05, 72);
  const Volume volume = volume_over(mesh);  // the slicer keeps a reference
  Slicer slicer(mesh, volume);
  SliceOptions options = TypeParam::options();
  options.element_ids = true;
  SliceImage image;
  slicer.slice(plane, x, options, image);
  int left = 0, right = 0;
  for (std::int64_t j = 0; j < 72; ++j)
    for (std::int64_t i = 0; i < 72; ++i)
      if (image.element_ids[j * 72 + i] >= 0) (i < 36 ? left : right)++;
  EXPECT_GT(left, 100);
  EXPECT_GT(right, 100);
  EXPECT_EQ(compare_with_brute_force<Element>(mesh, x, plane, TypeParam::options()).inside, left + right);
}

TYPED_TEST(SlicerHardCases, PlaneMissingTheMeshGivesAnEmptyImage) {
  const Mesh mesh = TypeParam::box(2, 2, 2, 1.0, 0.1);
  const std::vector<Vec3> x(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  const Volume volume = volume_over(mesh);  // the slicer keeps a reference
  Slicer slicer(mesh, volume);
  SliceOptions options = TypeParam::options();
  options.element_ids = options.rest_points = true;
  options.background = -3.0f;
  SliceImage image;
  const SliceStats stats =
      slicer.slice(testing::plane_through(Vec3(0, 0, 5), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.1, 16), x, options, image);
  EXPECT_EQ(stats.cut_elements, 0);
  EXPECT_EQ(stats.pixels_inside, 0);
  for (float v : image.intensity) EXPECT_EQ(v, -3.0f);
  for (auto id : image.element_ids) EXPECT_EQ(id, -1);
  for (double r : image.rest_points) EXPECT_TRUE(std::isnan(r));
}

TYPED_TEST(SlicerHardCases, NonFiniteNodeIsAnError) {
  const Mesh mesh = TypeParam::box(2, 2, 2, 1.0, 0.0);
  std::vector<Vec3> x(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  for (Vec3& p : x)
    if ((p - Vec3(1, 1, 1)).norm() < 1e-12) p.z() = std::numeric_limits<double>::infinity();
  const Volume volume = volume_over(mesh);  // the slicer keeps a reference
  Slicer slicer(mesh, volume);
  SliceImage image;
  EXPECT_THROW(slicer.slice(testing::plane_through(Vec3(1, 1, 1.2), Vec3(1, 0, 0), Vec3(0, 1, 0), 0.1, 8), x,
                            TypeParam::options(), image),
               InputError);
}

TYPED_TEST(SlicerHardCases, InvertedElementsAreFlaggedAndNoPixelIsGivenAnElementThatDoesNotHoldIt) {
  using Element = typename TypeParam::Element;
  const Mesh mesh = TypeParam::box(3, 3, 3, 1.0, 0.0);
  std::vector<Vec3> x(mesh.rest_nodes().begin(), mesh.rest_nodes().end());
  for (Vec3& p : x)
    if ((p - Vec3(1, 1, 1)).norm() < 1e-12) p = Vec3(2.3, 2.3, 1.9);  // through the opposite corner of its cell
  const ImagePlane plane = testing::plane_through(Vec3(1.5, 1.5, 1.5), Vec3(1, 0, 0), Vec3(0, 1, 0.2), 0.05, 64);
  const Volume volume = volume_over(mesh);  // the slicer keeps a reference
  Slicer slicer(mesh, volume);
  SliceOptions options = TypeParam::options();
  options.element_ids = true;
  SliceImage image;
  const SliceStats stats = slicer.slice(plane, x, options, image);
  EXPECT_GT(stats.inverted_elements, 0);
  EXPECT_FALSE(stats.first_inverted.empty());
  // Folded elements overlap, so a pixel may be tried by several; whatever element a pixel is
  // given must hold it, and the rest are flagged (-2) and counted.
  std::int64_t given = 0, flagged = 0;
  for (std::size_t k = 0; k < image.element_ids.size(); ++k) {
    const std::int32_t id = image.element_ids[k];
    flagged += id == -2;
    if (id < 0) continue;
    ++given;
    const Vec3 p = plane.pixel_centre(double(k % 64), double(k / 64));
    // A folded cell can map a point from two places, one outside it: the bracketing search
    // over the cell alone finds the one inside.
    InverseMapOptions whole_cell;
    whole_cell.bracket_margin = 0.0;
    const auto nodes = gather<Element>(mesh, x, static_cast<std::size_t>(id));
    InverseMapResult r = inverse_map<Element>(nodes, p, Element::centroid());
    if (!(r.converged && Element::contains(r.xi, 1e-8)))
      r = inverse_map<Element>(nodes, p, Element::centroid(), whole_cell);
    EXPECT_TRUE(r.converged && Element::contains(r.xi, 1e-8)) << "pixel " << k << " given element " << id;
  }
  EXPECT_GT(given, 1000);
  EXPECT_LE(flagged, stats.unresolved_pixels);
  std::cout << element_type_plural(mesh.element_type()) << " with a folded cell: " << stats.inverted_elements
            << " inverted cut elements, " << stats.unresolved_pixels << " pixel tries unresolved, " << flagged
            << " pixels flagged -2\n";
}

}  // namespace
}  // namespace warpslice
