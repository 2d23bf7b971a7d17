// Deformation models against independent references: patch tests, analytic uniaxial
// compression, beam theory, rigid motions, and the hard cases of DESIGN.md.
#include <cmath>
#include <numbers>
#include <random>
#include <type_traits>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/meshing/structured_mesh.hpp"
#include "warpslice/models/analytic_field.hpp"
#include "warpslice/models/corotational_fem.hpp"
#include "warpslice/models/linear_fem.hpp"
#include "warpslice/models/mass_spring.hpp"
#include "warpslice/models/probe_condensation.hpp"

namespace warpslice {
namespace {

const Material kGel{"gel", 15.0, 0.45};

std::unique_ptr<DeformationSource> make(const std::string& model, const Mesh& mesh, const MaterialMap& materials,
                                        NewtonOptions options = {},
                                        VolumetricIntegration integration = VolumetricIntegration::Full) {
  if (model == "linear") return std::make_unique<LinearFem>(mesh, materials, integration);
  if (model == "corotational") return std::make_unique<CorotationalFem>(mesh, materials, options, integration);
  return std::make_unique<MassSpring>(mesh, materials, options);
}

double max_error(std::span<const Vec3> a, const std::vector<Vec3>& b) {
  double worst = 0.0;
  for (std::size_t n = 0; n < a.size(); ++n) worst = std::max(worst, (a[n] - b[n]).norm());
  return worst;
}

// Hexahedra mixed as a hex-dominant mesher would: cell columns along z alternate hexahedra,
// pyramids (tets on the boundary) and wedges by (i + j) mod 3.
Mesh mixed_of(const Mesh& hexahedra, double cell) {
  return mixed_mesh(hexahedra, [&](std::size_t e) {
    Vec3 c = Vec3::Zero();
    for (std::int32_t n : hexahedra.element_nodes(e)) c += hexahedra.rest_nodes()[n] / 8.0;
    const int column = static_cast<int>(std::floor(c.x() / cell) + std::floor(c.y() / cell)) % 3;
    return column == 0 ? ElementType::Hex8 : column == 1 ? ElementType::Pyr5 : ElementType::Wedge6;
  });
}

// The same jittered block of side 4 as linear tets, 10-node tets, hexahedra, the hexahedra
// split into wedges and into pyramids, and a mix of all the linear types.
std::vector<Mesh> every_element_type(int cells, double jitter, std::uint64_t seed) {
  std::vector<Mesh> meshes;
  meshes.push_back(testing::box_mesh(cells, cells, cells, 4.0 / cells, Vec3::Zero(), jitter, seed));
  meshes.push_back(quadratic_tet_mesh(testing::box_mesh(cells, cells, cells, 4.0 / cells, Vec3::Zero(), jitter, seed)));
  meshes.push_back(testing::hex_box_mesh(cells, cells, cells, 4.0 / cells, Vec3::Zero(), jitter, seed));
  meshes.push_back(wedge_mesh(meshes.back()));
  meshes.push_back(pyramid_mesh(meshes[2]));
  meshes.push_back(mixed_of(meshes[2], 4.0 / cells));
  return meshes;
}

Vec3 corner_centroid(const Mesh& mesh, std::size_t e) {
  const auto nodes = mesh.element_nodes(e);
  const int corners = mesh.corners_per_element(e);
  Vec3 c = Vec3::Zero();
  for (int k = 0; k < corners; ++k) c += mesh.rest_nodes()[nodes[k]] / corners;
  return c;
}

double deformed_volume(const Mesh& mesh, const std::vector<Vec3>& x) {
  double v = 0.0;
  for (const auto& t : mesh.tets()) v += Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) / 6.0;
  return v;
}

// Boundary nodes follow an affine map; the interior must follow it exactly.
TEST(Fem, PatchTestIsExactForLinearAndCorotational) {
  const Mesh mesh = testing::box_mesh(3, 3, 3, 1.0, Vec3::Zero(), 0.25, 4);
  Mat3 g;
  g << 0.02, -0.01, 0.005, 0.003, -0.015, 0.01, 0.0, 0.004, 0.025;
  const AffineMap map(Mat3::Identity() + g, Vec3(0.1, -0.2, 0.05));
  BoundaryConditions bc;
  for (std::int32_t n : mesh.boundary_nodes()) {
    const Vec3 u = map.displacement(mesh.rest_nodes()[n]);
    bc.prescribed.push_back({n, {u.x(), u.y(), u.z()}});
  }
  std::vector<Vec3> exact;
  for (const Vec3& x : mesh.rest_nodes()) exact.push_back(map.displacement(x));
  for (const char* model : {"linear", "corotational"}) {
    auto fem = make(model, mesh, MaterialMap::uniform(mesh, kGel));
    fem->set_boundary_conditions(bc);
    const SolveReport report = fem->solve();
    ASSERT_TRUE(report.converged) << model << ": " << report.message;
    EXPECT_LT(max_error(fem->displacements(), exact), 1e-10 * g.norm()) << model;
  }
}

// A block on rollers compressed from the top: u_z = -d z / H, u_x = nu d x / H, u_y = nu d y / H.
TEST(Fem, UniaxialCompressionOnRollersMatchesTheAnalyticSolution) {
  const double height = 4.0, d = 0.04, nu = 0.3;
  const Mesh mesh = structured_tet_mesh({2, 2, 4}, Vec3(1, 1, 1), Vec3::Zero());
  BoundaryConditions bc;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3& x = mesh.rest_nodes()[n];
    const auto id = static_cast<std::int32_t>(n);
    std::array<std::optional<double>, 3> u{};
    if (x.z() == 0.0) u[2] = 0.0;
    if (x.z() == height) u[2] = -d;
    if (x.z() == 0.0 && x.x() == 0.0) u[0] = 0.0;  // keep the block from sliding
    if (x.z() == 0.0 && x.y() == 0.0) u[1] = 0.0;
    if (u[0] || u[1] || u[2]) bc.prescribed.push_back({id, u});
  }
  LinearFem fem(mesh, MaterialMap::uniform(mesh, {"", 10.0, nu}));
  fem.set_boundary_conditions(bc);
  ASSERT_TRUE(fem.solve().converged);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3& x = mesh.rest_nodes()[n];
    const Vec3 exact(nu * d * x.x() / height, nu * d * x.y() / height, -d * x.z() / height);
    EXPECT_LT((fem.displacements()[n] - exact).norm(), 1e-10 * d) << "node " << n;
  }
}

// Tip deflection of an end-loaded cantilever against Euler-Bernoulli P L^3 / (3 E I): linear tets
// are too stiff (shear locking) and approach the beam from below as the mesh is refined.
TEST(Fem, CantileverTipDeflectionConvergesTowardBeamTheory) {
  const double length = 10.0, side = 1.0, e = 100.0, load = 0.01;
  const double beam = load * std::pow(length, 3) / (3 * e * std::pow(side, 4) / 12.0);
  double previous = 0.0;
  for (int level : {1, 2, 4}) {
    const Mesh mesh = structured_tet_mesh({10 * level, level, level}, Vec3::Constant(side / level), Vec3::Zero());
    BoundaryConditions bc;
    std::vector<std::int32_t> tip;
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
      if (mesh.rest_nodes()[n].x() == 0.0) bc.fixed.push_back(static_cast<std::int32_t>(n));
      if (mesh.rest_nodes()[n].x() == length) tip.push_back(static_cast<std::int32_t>(n));
    }
    for (std::int32_t n : tip) bc.forces.push_back({n, Vec3(0, 0, -load / double(tip.size()))});
    LinearFem fem(mesh, MaterialMap::uniform(mesh, {"", e, 0.3}));
    fem.set_boundary_conditions(bc);
    ASSERT_TRUE(fem.solve().converged);
    double deflection = 0.0;
    for (std::int32_t n : tip) deflection -= fem.displacements()[n].z() / double(tip.size());
    const double ratio = deflection / beam;
    std::printf("cantilever %d x %d x %d cells: tip deflection %.4f of beam theory\n", 10 * level, level, level, ratio);
    EXPECT_GT(ratio, previous);  // converges from below
    EXPECT_LT(ratio, 1.05);
    previous = ratio;
  }
  EXPECT_GT(previous, 0.6);
}

// The cantilever of the test above, for any mesh maker; returns tip deflection / beam theory.
double cantilever_ratio(const Mesh& mesh, double nu, VolumetricIntegration integration) {
  const double length = 10.0, side = 1.0, e = 100.0, load = 0.01;
  const double beam = load * std::pow(length, 3) / (3 * e * std::pow(side, 4) / 12.0);
  BoundaryConditions bc;
  std::vector<std::int32_t> tip;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    if (mesh.rest_nodes()[n].x() == 0.0) bc.fixed.push_back(static_cast<std::int32_t>(n));
    if (std::abs(mesh.rest_nodes()[n].x() - length) < 1e-12) tip.push_back(static_cast<std::int32_t>(n));
  }
  for (std::int32_t n : tip) bc.forces.push_back({n, Vec3(0, 0, -load / double(tip.size()))});
  LinearFem fem(mesh, MaterialMap::uniform(mesh, {"", e, nu}), integration);
  fem.set_boundary_conditions(bc);
  EXPECT_TRUE(fem.solve().converged);
  double deflection = 0.0;
  for (std::int32_t n : tip) deflection -= fem.displacements()[n].z() / double(tip.size());
  return deflection / beam;
}

TEST(Fem, PatchTestIsExactForHexahedraWedgesPyramidsTenNodeTetsAndMixedMeshes) {
  Mat3 g;
  g << 0.02, -0.01, 0.005, 0.003, -0.015, 0.01, 0.0, 0.004, 0.025;
  const AffineMap map(Mat3::Identity() + g, Vec3(0.1, -0.2, 0.05));
  const Mesh hexes = testing::hex_box_mesh(3, 3, 3, 1.0, Vec3::Zero(), 0.25, 4);
  const Mesh quadratic = quadratic_tet_mesh(testing::box_mesh(2, 2, 2, 1.0, Vec3::Zero(), 0.25, 4));
  const Mesh wedges = wedge_mesh(hexes), pyramids = pyramid_mesh(hexes), mixed = mixed_of(hexes, 1.0);
  ASSERT_EQ(mixed.types_present().size(), 4u);
  for (const Mesh* mesh : {&hexes, &quadratic, &wedges, &pyramids, &mixed})
    for (auto integration : {VolumetricIntegration::Full, VolumetricIntegration::MeanDilatation})
      for (const char* model : {"linear", "corotational"}) {
        BoundaryConditions bc;
        for (std::int32_t n : mesh->boundary_nodes()) {
          const Vec3 u = map.displacement(mesh->rest_nodes()[n]);
          bc.prescribed.push_back({n, {u.x(), u.y(), u.z()}});
        }
        std::vector<Vec3> exact;
        for (const Vec3& x : mesh->rest_nodes()) exact.push_back(map.displacement(x));
        const NewtonOptions tight{100, 1e-12};  // so that the solver's tolerance stays below the test's
        auto fem = make(model, *mesh, MaterialMap::uniform(*mesh, kGel), tight, integration);
        fem->set_boundary_conditions(bc);
        const SolveReport report = fem->solve();
        ASSERT_TRUE(report.converged) << model << ": " << report.message;
        EXPECT_LT(max_error(fem->displacements(), exact), 1e-10 * g.norm())
            << model << " on " << describe_elements(*mesh);
      }
}

// At small loads the corotational model is the linear one: their difference shrinks with the
// square of the load (here a tenth of the load: about a hundredth of the difference).
TEST(Fem, CorotationalFemTendsToLinearFemAtSmallStrainForEveryElement) {
  for (const Mesh& mesh : every_element_type(3, 0.2, 8)) {
    auto difference = [&](double depth) {
      BoundaryConditions bc;
      for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
        const Vec3& x = mesh.rest_nodes()[n];
        if (x.z() == 0.0) bc.fixed.push_back(static_cast<std::int32_t>(n));
        if (x.z() == 4.0 && x.x() < 2.5)
          bc.prescribed.push_back({static_cast<std::int32_t>(n), {0.3 * depth, 0.0, -depth}});
      }
      LinearFem linear(mesh, MaterialMap::uniform(mesh, kGel));
      CorotationalFem corotational(mesh, MaterialMap::uniform(mesh, kGel));
      linear.set_boundary_conditions(bc);
      corotational.set_boundary_conditions(bc);
      EXPECT_TRUE(linear.solve().converged);
      const SolveReport report = corotational.solve();
      EXPECT_TRUE(report.converged) << report.message;
      return max_error(corotational.displacements(), {linear.displacements().begin(), linear.displacements().end()});
    };
    const double large = difference(0.4), small = difference(0.04);
    std::printf("%s: corotational - linear %.3g mm at 0.4 mm, %.3g mm at 0.04 mm\n", describe_elements(mesh).c_str(),
                large, small);
    EXPECT_GT(large, 1e-4);
    EXPECT_LT(small, 0.02 * large) << describe_elements(mesh);
  }
}

TEST(Fem, CantileverConvergesForEveryElementAndBBarHexahedraDoNotLockNearIncompressibility) {
  for (int level : {1, 2, 4}) {
    const std::array<int, 3> cells{10 * level, level, level};
    const Vec3 h = Vec3::Constant(1.0 / level);
    const double tets = cantilever_ratio(structured_tet_mesh(cells, h, Vec3::Zero()), 0.3, VolumetricIntegration::Full);
    const double quadratic = cantilever_ratio(quadratic_tet_mesh(structured_tet_mesh(cells, h, Vec3::Zero())), 0.3,
                                              VolumetricIntegration::Full);
    const Mesh hexes = structured_hex_mesh(cells, h, Vec3::Zero());
    const double hex = cantilever_ratio(hexes, 0.3, VolumetricIntegration::Full);
    const double hex_locked = cantilever_ratio(hexes, 0.499, VolumetricIntegration::Full);
    const double hex_reduced = cantilever_ratio(hexes, 0.499, VolumetricIntegration::MeanDilatation);
    std::printf(
        "cantilever %d x %d x %d cells, tip deflection / beam theory: linear tets %.4f, 10-node tets %.4f, "
        "hexahedra %.4f; nu 0.499: hexahedra %.4f full, %.4f B-bar\n",
        cells[0], cells[1], cells[2], tets, quadratic, hex, hex_locked, hex_reduced);
    EXPECT_GT(quadratic, tets);  // quadratic tets lock far less in bending
    EXPECT_GT(quadratic, 0.9);
    EXPECT_LT(quadratic, 1.05);
    EXPECT_GT(hex_reduced, 1.5 * hex_locked);  // the volumetric term no longer locks
    EXPECT_LT(hex, 1.05);
  }
}

// Turns the face x = 0 rigidly by `r`: its nodes get prescribed displacements, and `exact` the
// rigid displacement of every node.
BoundaryConditions rotated_face(const Mesh& mesh, const Mat3& r, std::vector<Vec3>& exact) {
  BoundaryConditions bc;
  exact.clear();
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3& x = mesh.rest_nodes()[n];
    exact.push_back(r * x - x);
    if (x.x() == 0.0)
      bc.prescribed.push_back({static_cast<std::int32_t>(n), {exact[n].x(), exact[n].y(), exact[n].z()}});
  }
  return bc;
}

// One face turned rigidly, the rest free: corotational FEM turns the whole block with no strain;
// linear FEM, linear in the rotation, changes the block's volume.
TEST(Fem, RigidRotationIsExactForCorotationalAndGrowsLinearFem) {
  const Mesh mesh = testing::box_mesh(4, 2, 2, 1.0, Vec3::Zero(), 0.15, 9);
  const double volume = deformed_volume(mesh, {mesh.rest_nodes().begin(), mesh.rest_nodes().end()});
  CorotationalFem corotational(mesh, MaterialMap::uniform(mesh, kGel));
  for (double degrees : {30.0, 60.0, 90.0}) {
    const Mat3 r = Eigen::AngleAxisd(degrees * std::numbers::pi / 180, Vec3(1, 1, 0).normalized()).toRotationMatrix();
    std::vector<Vec3> exact;
    const BoundaryConditions bc = rotated_face(mesh, r, exact);
    corotational.set_boundary_conditions(bc);
    const SolveReport report = corotational.solve();
    ASSERT_TRUE(report.converged) << degrees << " deg: " << report.message << " residual " << report.residual;
    EXPECT_LT(max_error(corotational.displacements(), exact), 1e-8 * 4.0) << degrees << " deg";
    LinearFem linear(mesh, MaterialMap::uniform(mesh, kGel));
    linear.set_boundary_conditions(bc);
    ASSERT_TRUE(linear.solve().converged);
    const double growth = deformed_volume(mesh, linear.deformed_nodes()) / volume - 1.0;
    std::printf("rotation %2.0f deg: corotational %d iterations; linear FEM volume change %+.1f %%\n", degrees,
                report.iterations, 100 * growth);
    EXPECT_GT(std::abs(growth), 0.01 * (degrees / 30.0));  // the linear model's known error
  }
}

// The same for 10-node tets and hexahedra, whose corotational forces carry the polar rotation's
// torque term, and for their spring networks.
TEST(Fem, RigidRotationIsStrainFreeForEveryElement) {
  const std::vector<Mesh> meshes = every_element_type(2, 0.15, 9);
  for (const Mesh& mesh : meshes)
    for (const char* model : {"corotational", "mass-spring"}) {
      auto fem = make(model, mesh, MaterialMap::uniform(mesh, kGel));
      for (double degrees : {45.0, 90.0}) {
        const Mat3 r =
            Eigen::AngleAxisd(degrees * std::numbers::pi / 180, Vec3(1, 1, 0).normalized()).toRotationMatrix();
        std::vector<Vec3> exact;
        fem->set_boundary_conditions(rotated_face(mesh, r, exact));
        const SolveReport report = fem->solve();
        ASSERT_TRUE(report.converged) << model << " on " << describe_elements(mesh) << ": " << report.message;
        EXPECT_LT(max_error(fem->displacements(), exact), 1e-7 * 4.0)
            << model << " on " << describe_elements(mesh) << ", " << degrees << " deg";
      }
    }
}

TEST(Fem, ProbeCondensationMatchesTheFullSolve) {
  const Mesh mesh = testing::box_mesh(5, 5, 4, 1.0, Vec3::Zero(), 0.2, 2);
  const MaterialMap materials = MaterialMap::uniform(mesh, kGel);
  std::vector<std::int32_t> fixed, candidates;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3& x = mesh.rest_nodes()[n];
    if (x.z() == 0.0) fixed.push_back(static_cast<std::int32_t>(n));
    if (x.z() == 4.0 && x.x() >= 1 && x.x() <= 4 && x.y() >= 1 && x.y() <= 4)
      candidates.push_back(static_cast<std::int32_t>(n));
  }
  const ProbeCondensation fast(mesh, materials, fixed, candidates);
  // Every free top node a candidate: candidates out of contact are free, so the answer must not change.
  std::vector<std::int32_t> whole_top;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (mesh.rest_nodes()[n].z() == 4.0) whole_top.push_back(static_cast<std::int32_t>(n));
  const ProbeCondensation wide(mesh, materials, fixed, whole_top);
  LinearFem full(mesh, materials);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (bool partial : {false, true}) {
    BoundaryConditions bc;
    bc.fixed = fixed;
    std::vector<PrescribedDisplacement> contact;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      if (partial && k % 3 == 0) continue;  // a third of the candidates out of contact
      contact.push_back({candidates[k], {u(rng), u(rng), -0.5 + u(rng)}});
    }
    bc.prescribed = contact;
    full.set_boundary_conditions(bc);
    ASSERT_TRUE(full.solve().converged);
    std::vector<Vec3> quick(mesh.num_nodes());
    fast.displacements(contact, {}, quick);
    double scale = 0.0;
    for (const Vec3& v : full.displacements()) scale = std::max(scale, v.norm());
    EXPECT_LT(max_error(full.displacements(), quick), 1e-9 * scale) << (partial ? "partial contact" : "full contact");
    std::vector<Vec3> from_wide(mesh.num_nodes());
    wide.displacements(contact, {}, from_wide);
    EXPECT_LT(max_error(full.displacements(), from_wide), 1e-9 * scale) << "all top nodes as candidates";
    // Only the nodes a frame needs.
    const std::vector<std::int32_t> some = {3, 17, 40};
    std::vector<Vec3> few(3);
    fast.displacements(contact, some, few);
    for (int k = 0; k < 3; ++k) EXPECT_LT((few[k] - full.displacements()[some[k]]).norm(), 1e-9 * scale);
  }
  std::vector<Vec3> out(1);
  EXPECT_THROW(
      fast.displacements(std::vector<PrescribedDisplacement>{{0, {0.0, 0.0, 0.0}}}, std::vector<std::int32_t>{0}, out),
      InputError);  // node 0 is fixed, not a candidate
  std::vector<Vec3> none(mesh.num_nodes(), Vec3::Ones());
  fast.displacements({}, {}, none);
  EXPECT_EQ(max_error(std::vector<Vec3>(mesh.num_nodes(), Vec3::Zero()), none), 0.0) << "no contact, no motion";
}

TEST(Fem, ProbeCondensationIsADeformationSourceThatRefusesConditionsItWasNotCondensedFor) {
  const Mesh mesh = testing::box_mesh(4, 4, 3, 1.0, Vec3::Zero(), 0.15, 4);
  const MaterialMap materials = MaterialMap::uniform(mesh, kGel);
  std::vector<std::int32_t> fixed, candidates;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Vec3& x = mesh.rest_nodes()[n];
    if (x.z() == 0.0) fixed.push_back(static_cast<std::int32_t>(n));
    if (x.z() == 3.0) candidates.push_back(static_cast<std::int32_t>(n));
  }
  ProbeCondensation condensed(mesh, materials, fixed, candidates);
  DeformationSource& source = condensed;
  EXPECT_EQ(source.name(), "condensed-linear");
  LinearFem full(mesh, materials);
  BoundaryConditions bc;
  bc.fixed = fixed;
  for (std::size_t k = 0; k < candidates.size(); k += 2) bc.prescribed.push_back({candidates[k], {0.1, -0.05, -0.4}});
  source.set_boundary_conditions(bc);
  EXPECT_TRUE(source.solve().converged);
  full.set_boundary_conditions(bc);
  ASSERT_TRUE(full.solve().converged);
  double scale = 0.0;
  for (const Vec3& v : full.displacements()) scale = std::max(scale, v.norm());
  EXPECT_GT(scale, 0.1);
  EXPECT_LT(
      max_error(full.displacements(), std::vector<Vec3>(source.displacements().begin(), source.displacements().end())),
      1e-9 * scale);

  BoundaryConditions loaded = bc;
  loaded.forces.push_back({candidates[1], Vec3(0, 0, -1)});
  EXPECT_THROW(source.set_boundary_conditions(loaded), InputError);
  BoundaryConditions off_candidates = bc;
  for (std::size_t n = 0; n < mesh.num_nodes() && off_candidates.prescribed.size() == bc.prescribed.size(); ++n)
    if (mesh.rest_nodes()[n].z() == 1.0)
      off_candidates.prescribed.push_back({static_cast<std::int32_t>(n), {0.0, 0.0, 0.0}});
  BoundaryConditions extra_fixed = bc;
  extra_fixed.fixed.push_back(candidates[1]);
  BoundaryConditions fewer_fixed = bc;
  fewer_fixed.fixed.pop_back();
  BoundaryConditions partial = bc;
  partial.prescribed[0].u[2].reset();
  BoundaryConditions twice = bc;
  twice.prescribed.push_back(twice.prescribed.front());
  for (const BoundaryConditions* refused : {&off_candidates, &extra_fixed, &fewer_fixed, &partial, &twice})
    EXPECT_THROW(source.set_boundary_conditions(*refused), InputError);
  // A refused set leaves the last one in place.
  EXPECT_TRUE(source.solve().converged);
  EXPECT_LT(
      max_error(full.displacements(), std::vector<Vec3>(source.displacements().begin(), source.displacements().end())),
      1e-9 * scale);
  // Sources keep the mesh by reference: temporaries do not compile.
  static_assert(!std::is_constructible_v<LinearFem, Mesh&&, MaterialMap>);
  static_assert(!std::is_constructible_v<CorotationalFem, Mesh&&, MaterialMap>);
  static_assert(!std::is_constructible_v<MassSpring, Mesh&&, MaterialMap>);
  static_assert(!std::is_constructible_v<ProbeCondensation, Mesh&&, const MaterialMap&, std::span<const std::int32_t>,
                                         std::span<const std::int32_t>>);
  static_assert(std::is_constructible_v<LinearFem, const Mesh&, MaterialMap>);
}

TEST(MassSpring, RigidMotionIsStrainFree) {
  const Mesh mesh = testing::box_mesh(4, 2, 2, 1.0, Vec3::Zero(), 0.1, 5);
  MassSpring springs(mesh, MaterialMap::uniform(mesh, kGel));
  const Mat3 r = Eigen::AngleAxisd(1.0, Vec3(0, 0, 1)).toRotationMatrix();
  std::vector<Vec3> exact;
  springs.set_boundary_conditions(rotated_face(mesh, r, exact));
  const SolveReport report = springs.solve();
  ASSERT_TRUE(report.converged) << report.message << " after " << report.iterations << " residual " << report.residual;
  EXPECT_LT(max_error(springs.displacements(), exact), 1e-7);
}

// The hard cases of DESIGN.md, for every model on every element type.
TEST(Fem, HardCasesConvergeOrReportAClearFailure) {
  for (const Mesh& mesh : every_element_type(3, 0.2, 6)) {
    const std::string type = describe_elements(mesh);
    auto indent = [&](double depth) {
      BoundaryConditions bc;
      for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
        const Vec3& x = mesh.rest_nodes()[n];
        if (x.z() == 0.0) bc.fixed.push_back(static_cast<std::int32_t>(n));
        if (x.z() == 4.0 && std::abs(x.x() - 2) <= 1 && std::abs(x.y() - 2) <= 1)
          bc.prescribed.push_back({static_cast<std::int32_t>(n), {0.0, 0.0, -depth}});
      }
      return bc;
    };
    // Nearly incompressible: every model solves (linear tets lock, but the solve is sound).
    for (const char* model : {"linear", "corotational", "mass-spring"}) {
      auto fem = make(model, mesh, MaterialMap::uniform(mesh, {"", 15.0, 0.499}));
      fem->set_boundary_conditions(indent(0.5));
      const SolveReport report = fem->solve();
      EXPECT_TRUE(report.converged) << model << " on " << type << ": " << report.message << " after "
                                    << report.iterations;
    }
    // An inclusion 1000x softer than its surroundings.
    MaterialMap soft = MaterialMap::uniform(mesh, kGel);
    soft.materials.push_back({"soft", kGel.youngs_modulus / 1000, 0.45});
    for (std::size_t e = 0; e < mesh.num_elements(); ++e)
      if ((corner_centroid(mesh, e) - Vec3(2, 2, 2)).norm() < 1.2) soft.element_material[e] = 1;
    for (const char* model : {"linear", "corotational", "mass-spring"}) {
      auto fem = make(model, mesh, soft);
      fem->set_boundary_conditions(indent(0.5));
      EXPECT_TRUE(fem->solve().converged) << model << " on " << type;
    }
    // An indentation deep enough to invert elements: converge, or say why not; never loop.
    NewtonOptions capped;
    capped.max_iterations = 30;
    for (const char* model : {"corotational", "mass-spring"}) {
      auto fem = make(model, mesh, MaterialMap::uniform(mesh, kGel), capped);
      fem->set_boundary_conditions(indent(3.5));
      const SolveReport report = fem->solve();
      std::printf("%s on %s, 3.5 mm into 4 mm: %s after %d iterations%s%s\n", model, type.c_str(),
                  report.converged ? "converged" : "failed", report.iterations, report.message.empty() ? "" : ": ",
                  report.message.c_str());
      EXPECT_LE(report.iterations, 30 * 127) << model;  // the cap per substep, over at most 1 + 2 + ... + 64 substeps
      if (!report.converged) {
        EXPECT_FALSE(report.message.empty()) << model << " on " << type;
      }
      for (const Vec3& u : fem->displacements()) EXPECT_TRUE(u.allFinite()) << model << " on " << type;
    }
    // Too few constraints (a floating body under a force): a clear failure, not garbage.
    BoundaryConditions floating;
    floating.forces.push_back({0, Vec3(0, 0, 1)});
    for (const char* model : {"linear", "corotational", "mass-spring"}) {
      auto fem = make(model, mesh, MaterialMap::uniform(mesh, kGel), capped);
      fem->set_boundary_conditions(floating);
      const SolveReport report = fem->solve();
      EXPECT_FALSE(report.converged) << model << " on " << type;
      EXPECT_FALSE(report.message.empty()) << model << " on " << type;
    }
  }
}

TEST(BoundaryConditions, ConflictsAndBadIdsAreErrors) {
  const Mesh mesh = testing::box_mesh(1, 1, 1);
  LinearFem fem(mesh, MaterialMap::uniform(mesh, kGel));
  BoundaryConditions bc;
  bc.fixed = {0};
  bc.prescribed = {{0, {0.5, std::nullopt, std::nullopt}}};
  EXPECT_THROW(fem.set_boundary_conditions(bc), InputError);
  bc.prescribed = {{99, {0.0, 0.0, 0.0}}};
  EXPECT_THROW(fem.set_boundary_conditions(bc), InputError);
  bc.prescribed = {{1, {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}}};
  EXPECT_THROW(fem.set_boundary_conditions(bc), InputError);
  MaterialMap bad = MaterialMap::uniform(mesh, {"rubber", 10.0, 0.5});
  EXPECT_THROW(LinearFem(mesh, bad), InputError);
}

}  // namespace
}  // namespace warpslice
