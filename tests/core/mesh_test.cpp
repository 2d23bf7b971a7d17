#include "warpslice/core/mesh.hpp"

#include <random>
#include <set>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/elements/element_map.hpp"
#include "warpslice/elements/element_registry.hpp"
#include "warpslice/elements/hex8.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

namespace warpslice {
namespace {

std::vector<Vec3> unit_tet_nodes() { return {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}; }

TEST(Mesh, BoxMeshHasConsistentAdjacency) {
  const Mesh mesh = testing::box_mesh(3, 2, 2);
  EXPECT_EQ(mesh.num_elements(), 3u * 2 * 2 * 6);
  EXPECT_EQ(mesh.num_nodes(), 4u * 3 * 3);
  EXPECT_EQ(mesh.num_reoriented(), mesh.num_elements() / 2);  // half of the Kuhn tets come negative
  // Each cube face is split into two triangles: boundary = 2 * surface squares.
  EXPECT_EQ(mesh.boundary_faces().size(), 2u * 2 * (3 * 2 + 3 * 2 + 2 * 2));
  for (std::size_t e = 0; e < mesh.num_elements(); ++e)
    for (int f = 0; f < 4; ++f) {
      const std::int32_t n = mesh.face_neighbor(static_cast<std::int32_t>(e), f);
      if (n < 0) continue;
      int back = 0;
      for (int g = 0; g < 4; ++g) back += mesh.face_neighbor(n, g) == static_cast<std::int32_t>(e);
      EXPECT_EQ(back, 1);
    }
  for (const auto& t : mesh.tets()) {
    const auto x = mesh.rest_nodes();
    EXPECT_GT(Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]), 0.0);
  }
  // Euler characteristic of a ball: V - E + F - T = 1.
  const std::int64_t faces =
      (4 * static_cast<std::int64_t>(mesh.num_elements()) + static_cast<std::int64_t>(mesh.boundary_faces().size())) /
      2;
  EXPECT_EQ(static_cast<std::int64_t>(mesh.num_nodes()) - static_cast<std::int64_t>(mesh.edges().size()) + faces -
                static_cast<std::int64_t>(mesh.num_elements()),
            1);
}

TEST(Mesh, RejectsIndexOutOfRange) {
  try {
    Mesh(unit_tet_nodes(), {{0, 1, 2, 7}}, "bad.vtu");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.vtu: element 0 refers to node 7"), std::string::npos) << e.what();
  }
}

TEST(Mesh, RejectsRepeatedNode) { EXPECT_THROW(Mesh(unit_tet_nodes(), {{0, 1, 1, 3}}), InputError); }

TEST(Mesh, RejectsZeroVolume) {
  std::vector<Vec3> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_THROW(Mesh(flat, {{0, 1, 2, 3}}), InputError);
}

TEST(Mesh, RejectsNonFiniteCoordinate) {
  auto nodes = unit_tet_nodes();
  nodes[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Mesh(nodes, {{0, 1, 2, 3}}), InputError);
}

TEST(Mesh, RejectsFaceSharedByThreeElements) {
  std::vector<Vec3> nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {0.3, 0.3, 2}};
  EXPECT_THROW(Mesh(nodes, {{0, 1, 2, 3}, {0, 1, 2, 4}, {0, 1, 2, 5}}), InputError);
}

TEST(Mesh, ReorientsNegativeTets) {
  const Mesh mesh(unit_tet_nodes(), {{0, 2, 1, 3}});
  EXPECT_EQ(mesh.num_reoriented(), 1u);
  const auto& t = mesh.tets()[0];
  const auto x = mesh.rest_nodes();
  EXPECT_GT(Tet4::six_signed_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]), 0.0);
}

TEST(Mesh, DeformedNodesRejectsNonFiniteDisplacement) {
  const Mesh mesh(unit_tet_nodes(), {{0, 1, 2, 3}});
  DataArray u{3, std::vector<double>(15, 0.0)};
  u.values[7] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(deformed_nodes(mesh, u, "d.vtu"), InputError);
  u.values.resize(12);
  EXPECT_THROW(deformed_nodes(mesh, u, "d.vtu"), InputError);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::vector<std::int32_t> unit_hex() { return {0, 1, 2, 3, 4, 5, 6, 7}; }
std::vector<Vec3> unit_cube_nodes() {
  std::vector<Vec3> nodes;
  for (const auto& c : Hex8::kCorners) nodes.emplace_back(c[0], c[1], c[2]);
  return nodes;
}

TEST(Mesh, StructuredHexMeshHasConsistentAdjacency) {
  const Mesh mesh = structured_hex_mesh({3, 3, 3}, Vec3::Constant(2.0), Vec3::Zero());
  EXPECT_EQ(mesh.element_type(), ElementType::Hex8);
  EXPECT_EQ(mesh.num_elements(), 27u);
  EXPECT_EQ(mesh.num_nodes(), 64u);
  EXPECT_EQ(mesh.boundary_faces().size(), 6u * 9);
  EXPECT_EQ(mesh.boundary_nodes().size(), 64u - 8);
  EXPECT_EQ(mesh.edges().size(), 3u * 3 * 4 * 4);
  EXPECT_TRUE(mesh.tets().empty());
  for (std::size_t e = 0; e < mesh.num_elements(); ++e)
    for (int f = 0; f < 6; ++f) {
      const std::int32_t n = mesh.face_neighbor(static_cast<std::int32_t>(e), f);
      if (n < 0) continue;
      // Across face 2d + side lies the neighbour's face 2d + (1 - side) in a structured grid.
      EXPECT_EQ(mesh.face_neighbor(n, f ^ 1), static_cast<std::int32_t>(e));
    }
}

TEST(Mesh, StructuredMeshesTooLargeToHoldAreErrorsNotAllocations) {
  const std::string error = error_of([] {
    structured_hex_mesh({10000, 10000, 10000}, Vec3::Constant(1.0), Vec3::Zero());
  });
  EXPECT_NE(error.find("10000 x 10000 x 10000 cells"), std::string::npos) << error;
  EXPECT_THROW(structured_tet_mesh({2000, 2000, 100}, Vec3::Constant(1.0), Vec3::Zero()), InputError);
  EXPECT_THROW(structured_hex_mesh({2, 0, 2}, Vec3::Constant(1.0), Vec3::Zero()), InputError);
}

TEST(Mesh, MirroredHexahedraAreReorientedTwistedOnesAreErrors) {
  const Mesh mirrored(unit_cube_nodes(), ElementType::Hex8, {0, 3, 2, 1, 4, 7, 6, 5});
  EXPECT_EQ(mirrored.num_reoriented(), 1u);
  auto twisted = unit_cube_nodes();
  std::swap(twisted[6], twisted[7]);  // top face crossed over itself
  const std::string error = error_of([&] { Mesh(twisted, ElementType::Hex8, unit_hex(), "twist.vtu"); });
  EXPECT_NE(error.find("twist.vtu: element 0"), std::string::npos) << error;
  EXPECT_NE(error.find("inverted, twisted or flat"), std::string::npos) << error;
  auto flat = unit_cube_nodes();
  for (int k = 4; k < 8; ++k) flat[k].z() = 0.0;
  EXPECT_THROW(Mesh(flat, ElementType::Hex8, unit_hex()), InputError);
  EXPECT_THROW(Mesh(unit_cube_nodes(), ElementType::Hex8, {0, 1, 2, 3, 4, 5, 6}), InputError);  // 7 ids
}

TEST(Mesh, AHexahedronPositiveAtItsCheckedPointsButFoldedInsideIsAnError) {
  // Drawn at random until one is positive at its corners and Gauss points but folds between them.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.55, 0.55);
  for (int trial = 0; trial < 20000; ++trial) {
    auto nodes = unit_cube_nodes();
    for (Vec3& p : nodes) p += Vec3(u(rng), u(rng), u(rng));
    ElementNodes<Hex8> x;
    std::copy(nodes.begin(), nodes.end(), x.begin());
    bool positive_where_checked = true;
    for (const auto& c : Hex8::kCorners)
      positive_where_checked =
          positive_where_checked && map_jacobian<Hex8>(x, Vec3(c[0], c[1], c[2])).determinant() > 0.01;
    for (const QuadraturePoint& q : Hex8::quadrature())
      positive_where_checked = positive_where_checked && map_jacobian<Hex8>(x, q.xi).determinant() > 0.01;
    double lowest = INFINITY;
    for (int a = 0; a <= 16; ++a)
      for (int b = 0; b <= 16; ++b)
        for (int c = 0; c <= 16; ++c)
          lowest = std::min(lowest, map_jacobian<Hex8>(x, Vec3(a, b, c) / 16.0).determinant());
    if (!positive_where_checked || lowest > -0.01) continue;
    const std::string error = error_of([&] { Mesh(nodes, ElementType::Hex8, unit_hex(), "fold.vtu"); });
    EXPECT_NE(error.find("fold.vtu: element 0"), std::string::npos) << error;
    EXPECT_NE(error.find("folds inside"), std::string::npos) << error;
    return;
  }
  FAIL() << "no cell positive where checked but folded inside was drawn";
}

TEST(Mesh, TenNodeTetsKeepTheirMidEdgeNodesAndAFoldedOneIsAnError) {
  const Mesh linear = testing::box_mesh(2, 2, 2);
  const Mesh quadratic = quadratic_tet_mesh(linear);
  EXPECT_EQ(quadratic.element_type(), ElementType::Tet10);
  EXPECT_EQ(quadratic.num_nodes(), linear.num_nodes() + linear.edges().size());
  ASSERT_EQ(quadratic.tets().size(), linear.tets().size());
  for (std::size_t e = 0; e < linear.num_elements(); ++e) EXPECT_EQ(quadratic.tets()[e], linear.tets()[e]);
  // Every node of a boundary face counts, mid-edge ones too: a 2 x 2 x 2 box has 26 corner
  // nodes and 6 * 16 + ... boundary edges; just check mid-edge nodes are there.
  EXPECT_GT(quadratic.boundary_nodes().size(), linear.boundary_nodes().size());
  std::vector<Vec3> nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& e : Tet4::kEdges) nodes.push_back(0.5 * (nodes[e[0]] + nodes[e[1]]));
  nodes[4] = Vec3(0.5, 0.0, 1.2);  // the (0, 1) edge bent far past the opposite corner
  std::vector<std::int32_t> ids(10);
  for (int k = 0; k < 10; ++k) ids[k] = k;
  const std::string error = error_of([&] { Mesh(nodes, ElementType::Tet10, ids, "bent.vtu"); });
  EXPECT_NE(error.find("bent.vtu: element 0 (10-node tet"), std::string::npos) << error;
}

TEST(Mesh, FromGridReadsHexahedraAndATenNodeTetMixesWithNothing) {
  UnstructuredGrid grid = to_unstructured_grid(structured_hex_mesh({2, 1, 1}, Vec3::Constant(1.0), Vec3::Zero()));
  EXPECT_EQ(grid.cell_types[0], 12);
  const Mesh back = Mesh::from_grid(grid, "hex.vtu");
  EXPECT_EQ(back.element_type(), ElementType::Hex8);
  EXPECT_FALSE(back.is_mixed());
  EXPECT_EQ(back.num_elements(), 2u);
  // A 10-node tet on the far side of the hexahedra, sharing no node with them.
  for (const Vec3& p : {Vec3(5, 0, 0), Vec3(6, 0, 0), Vec3(5, 1, 0), Vec3(5, 0, 1)}) grid.points.push_back(p);
  const auto first = static_cast<std::int64_t>(grid.points.size()) - 4;
  for (const auto& [a, b] :
       std::array<std::array<std::int64_t, 2>, 6>{{{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}}})
    grid.points.push_back(0.5 * (grid.points[first + a] + grid.points[first + b]));
  grid.cell_types.push_back(24);
  for (std::int64_t k = 0; k < 10; ++k) grid.connectivity.push_back(first + k);
  grid.cell_offsets.push_back(static_cast<std::int64_t>(grid.connectivity.size()));
  const std::string error = error_of([&] { Mesh::from_grid(grid, "mixed.vtu"); });
  EXPECT_NE(error.find("mixed.vtu: element 2 is a 10-node tet in a mesh of several element types"), std::string::npos)
      << error;
}

}  // namespace
}  // namespace warpslice

namespace warpslice {
namespace {

double total_volume(const Mesh& mesh) {
  double volume = 0.0;
  for (std::size_t e = 0; e < mesh.num_elements(); ++e)
    visit_element(mesh.element_type(e), [&](auto element) {
      using Element = decltype(element);
      ElementNodes<Element> x;
      const auto nodes = mesh.element_nodes(e);
      for (int k = 0; k < Element::kNumNodes; ++k) x[k] = mesh.rest_nodes()[nodes[k]];
      for (const QuadraturePoint& q : Element::quadrature())
        volume += q.weight * map_jacobian<Element>(x, q.xi).determinant();
    });
  return volume;
}

TEST(Mesh, WedgeAndPyramidMeshesFillTheirHexahedraAndConform) {
  const Mesh hexahedra = structured_hex_mesh({2, 3, 2}, Vec3(1.0, 2.0, 1.5), Vec3::Zero());
  const Mesh wedges = wedge_mesh(hexahedra);
  EXPECT_EQ(wedges.element_type(), ElementType::Wedge6);
  EXPECT_EQ(wedges.num_elements(), 2 * hexahedra.num_elements());
  EXPECT_EQ(wedges.num_reoriented(), 0u) << "written in VTK's order";
  // Every hexahedron face on the boundary: one quadrilateral on the sides, two triangles below and above.
  EXPECT_EQ(wedges.boundary_faces().size(), 2u * (2 * 2 + 3 * 2) + 2u * 2 * (2 * 3));
  const Mesh pyramids = pyramid_mesh(hexahedra);
  EXPECT_EQ(pyramids.element_type(), ElementType::Pyr5);
  EXPECT_EQ(pyramids.num_elements(), 6 * hexahedra.num_elements());
  EXPECT_EQ(pyramids.num_nodes(), hexahedra.num_nodes() + hexahedra.num_elements());
  EXPECT_EQ(pyramids.num_reoriented(), 0u);
  EXPECT_EQ(pyramids.boundary_faces().size(), hexahedra.boundary_faces().size());
  const double box = 2.0 * 6.0 * 3.0;
  EXPECT_NEAR(total_volume(wedges), box, 1e-12 * box);
  EXPECT_NEAR(total_volume(pyramids), box, 1e-12 * box);
  EXPECT_THROW(wedge_mesh(structured_tet_mesh({1, 1, 1}, Vec3::Constant(1.0), Vec3::Zero())), InputError);
}

TEST(Mesh, WedgesAndPyramidsGoThroughVtuAndLegacyFilesUnchanged) {
  const Mesh hexahedra = structured_hex_mesh({2, 2, 1}, Vec3::Constant(1.0), Vec3::Zero());
  for (const Mesh& mesh : {wedge_mesh(hexahedra), pyramid_mesh(hexahedra)}) {
    const UnstructuredGrid grid = to_unstructured_grid(mesh);
    EXPECT_EQ(grid.cell_types[0], vtk_cell_type(mesh.element_type()));
    const Mesh back = Mesh::from_grid(grid, "round trip");
    EXPECT_EQ(back.element_type(), mesh.element_type());
    EXPECT_TRUE(std::equal(back.connectivity().begin(), back.connectivity().end(), mesh.connectivity().begin(),
                           mesh.connectivity().end()));
  }
}

TEST(Mesh, AWedgeInGmshOrderIsReorientedAndAFlatPyramidIsAnError) {
  // Gmsh (and Exodus) point triangle 0-1-2 towards 3-4-5: the mirror of VTK's order.
  const std::vector<Vec3> prism{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  const Mesh gmsh_order(prism, ElementType::Wedge6, {0, 1, 2, 3, 4, 5}, "gmsh.vtu");
  EXPECT_EQ(gmsh_order.num_reoriented(), 1u);
  const Mesh vtk_order(prism, ElementType::Wedge6, {0, 2, 1, 3, 5, 4}, "vtk.vtu");
  EXPECT_EQ(vtk_order.num_reoriented(), 0u);
  // The apex below the base is the mirrored pyramid; in the base's plane, a flat one.
  std::vector<Vec3> pyramid{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, -1}};
  EXPECT_EQ(Mesh(pyramid, ElementType::Pyr5, {0, 1, 2, 3, 4}).num_reoriented(), 1u);
  pyramid[4].z() = 0.0;
  const std::string error = error_of([&] { Mesh(pyramid, ElementType::Pyr5, {0, 1, 2, 3, 4}, "flat.vtu"); });
  EXPECT_NE(error.find("flat.vtu: element 0 (pyramid"), std::string::npos) << error;
}

}  // namespace
}  // namespace warpslice

namespace warpslice {
namespace {

TEST(Mesh, AMixedMeshOfEveryLinearTypeConformsAcrossTypesAndFillsItsBox) {
  const Vec3 cell(1.0, 2.0, 1.5);
  const Mesh mesh = mixed_box_mesh({6, 2, 3}, cell, Vec3::Zero());
  ASSERT_TRUE(mesh.is_mixed());
  EXPECT_THROW(static_cast<void>(mesh.element_type()), std::logic_error);
  const std::vector<ElementType> present(mesh.types_present().begin(), mesh.types_present().end());
  EXPECT_EQ(present,
            (std::vector<ElementType>{ElementType::Tet4, ElementType::Hex8, ElementType::Wedge6, ElementType::Pyr5}));
  // Thirds of 12 cells each: hexahedra; pyramids, every cell on the box's boundary here, its
  // boundary bases as two tets each; wedges.
  EXPECT_EQ(mesh.num_elements_of(ElementType::Hex8), 12u);
  EXPECT_EQ(mesh.num_elements_of(ElementType::Wedge6), 24u);
  std::size_t boundary_bases = 0;
  const Mesh hexahedra = structured_hex_mesh({6, 2, 3}, cell, Vec3::Zero());
  for (const BoundaryFace& f : hexahedra.boundary_faces()) {
    Vec3 c = Vec3::Zero();
    for (std::int32_t n : hexahedra.element_nodes(std::size_t(f.element))) c += hexahedra.rest_nodes()[n];
    boundary_bases += c.x() / 8.0 > 2.0 && c.x() / 8.0 < 4.0;
  }
  EXPECT_EQ(mesh.num_elements_of(ElementType::Tet4), 2 * boundary_bases);
  EXPECT_EQ(mesh.num_elements_of(ElementType::Pyr5), 6 * 12 - boundary_bases);
  EXPECT_EQ(describe_elements(mesh),
            fmt::format("mixed elements ({} linear tets, 12 hexahedra, 24 wedges, {} pyramids)", 2 * boundary_bases,
                        6 * 12 - boundary_bases));
  EXPECT_EQ(mesh.num_reoriented(), 0u);
  EXPECT_NEAR(total_volume(mesh), 6.0 * 2.0 * 3.0 * cell.prod(), 1e-9);
  // Neighbours are mutual, and every pair of types that can meet does: hexahedron-pyramid and
  // pyramid-wedge across quadrilaterals, pyramid-tet across triangles.
  std::set<std::pair<ElementType, ElementType>> meetings;
  for (std::size_t e = 0; e < mesh.num_elements(); ++e)
    for (int f = 0; f < mesh.faces_per_element(e); ++f) {
      const std::int32_t n = mesh.face_neighbor(static_cast<std::int32_t>(e), f);
      if (n < 0) continue;
      int back = 0;
      for (int g = 0; g < mesh.faces_per_element(std::size_t(n)); ++g)
        back += mesh.face_neighbor(n, g) == static_cast<std::int32_t>(e);
      EXPECT_EQ(back, 1);
      meetings.insert({mesh.element_type(e), mesh.element_type(std::size_t(n))});
    }
  for (const auto& [a, b] :
       {std::pair{ElementType::Hex8, ElementType::Pyr5}, std::pair{ElementType::Pyr5, ElementType::Wedge6},
        std::pair{ElementType::Pyr5, ElementType::Tet4}, std::pair{ElementType::Tet4, ElementType::Tet4}})
    EXPECT_TRUE(meetings.count({a, b}) == 1 && meetings.count({b, a}) == 1)
        << element_type_name(a) << " and " << element_type_name(b) << " never meet";
  EXPECT_EQ(meetings.count({ElementType::Hex8, ElementType::Tet4}), 0u);
  // The boundary is the box's: its faces' areas add up to the box's surface.
  const double area = testing::boundary_area(mesh);
  const Vec3 box(6.0 * cell.x(), 2.0 * cell.y(), 3.0 * cell.z());
  EXPECT_NEAR(area, 2.0 * (box.x() * box.y() + box.y() * box.z() + box.x() * box.z()), 1e-9);
  // Through a file's grid, cell by cell.
  const UnstructuredGrid grid = to_unstructured_grid(mesh);
  const Mesh back = Mesh::from_grid(grid, "mixed.vtu");
  ASSERT_TRUE(back.is_mixed());
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    EXPECT_EQ(grid.cell_types[e], vtk_cell_type(mesh.element_type(e)));
    ASSERT_EQ(back.element_type(e), mesh.element_type(e));
  }
  EXPECT_TRUE(std::equal(back.connectivity().begin(), back.connectivity().end(), mesh.connectivity().begin(),
                         mesh.connectivity().end()));
}

TEST(Mesh, AQuadrilateralFaceOverTwoTrianglesIsRefusedAsNotConforming) {
  // Two hexahedra stacked in z, the upper one as two wedges: its bottom triangles lie on the
  // lower hexahedron's top face without matching it.
  const Mesh stack = structured_hex_mesh({1, 1, 2}, Vec3::Constant(1.0), Vec3::Zero());
  const std::string error = error_of([&] {
    mixed_mesh(stack, [&](std::size_t e) {
      Vec3 c = Vec3::Zero();
      for (std::int32_t n : stack.element_nodes(e)) c += stack.rest_nodes()[n];
      return c.z() / 8.0 < 1.0 ? ElementType::Hex8 : ElementType::Wedge6;
    });
  });
  EXPECT_NE(error.find("mixed mesh: the mesh does not conform: quadrilateral face"), std::string::npos) << error;
  EXPECT_NE(error.find("of element 0 (hexahedron) and triangular face"), std::string::npos) << error;
  EXPECT_NE(error.find("(wedge)"), std::string::npos) << error;
  // Counts that do not add up, and a type out of range, are refused by name.
  const std::vector<Vec3> x = unit_tet_nodes();
  EXPECT_NE(error_of([&] {
              Mesh(x, std::vector{ElementType::Tet4, ElementType::Pyr5}, {0, 1, 2, 3, 0, 1, 2}, "m");
            }).find("m: the 2 elements have 9 nodes together, but 7 node ids were given"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              Mesh(x, std::vector{static_cast<ElementType>(9)}, {0, 1, 2, 3}, "m");
            }).find("m: element type 9 is not one of warpslice's"),
            std::string::npos);
}

}  // namespace
}  // namespace warpslice
