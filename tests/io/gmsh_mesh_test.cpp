// Gmsh's .msh files as Gmsh 4.8 writes them (tests/data/gmsh, from the .geo files beside them by
// scripts/make_gmsh_fixtures.sh): ASCII and binary MSH 4.1 and ASCII MSH 2.2 read alike, the node
// orders match Gmsh's own VTK export, physical volumes become material ids, what warpslice writes
// reads back unchanged, and bad files fail with the file's name and the reason.
#include <map>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/gmsh_mesh.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/vtk_unstructured_grid.hpp"
#include "warpslice/meshing/structured_mesh.hpp"

namespace warpslice {
namespace {

const std::filesystem::path kGmsh = std::filesystem::path(WARPSLICE_TEST_DATA) / "gmsh";

void expect_same_cells(const UnstructuredGrid& a, const UnstructuredGrid& b, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t k = 0; k < a.points.size(); ++k) ASSERT_LT((a.points[k] - b.points[k]).norm(), 1e-12) << k;
  EXPECT_EQ(a.cell_types, b.cell_types);
  EXPECT_EQ(a.cell_offsets, b.cell_offsets);
  EXPECT_EQ(a.connectivity, b.connectivity);
}

TEST(GmshMesh, AsciiAndBinaryFilesOfEveryTypeReadAlikeWithTheirPhysicalVolumes) {
  const struct {
    const char* name;
    ElementType type;
    std::size_t cells;
    double material;
  } cases[] = {
      {"hex", ElementType::Hex8, 8, 3}, {"prism", ElementType::Wedge6, 16, 5}, {"tet", ElementType::Tet4, 0, -1}};
  for (const auto& c : cases) {
    const UnstructuredGrid ascii = read_mesh_file(kGmsh / fmt::format("{}_ascii.msh", c.name));
    const UnstructuredGrid binary = read_mesh_file(kGmsh / fmt::format("{}_binary.msh", c.name));
    expect_same_cells(ascii, binary, c.name);
    const Mesh mesh = Mesh::from_grid(ascii, c.name);
    EXPECT_EQ(mesh.element_type(), c.type) << c.name;
    EXPECT_EQ(mesh.num_reoriented(), 0u) << c.name << ": converted to VTK's positive order";
    if (c.cells > 0) {
      EXPECT_EQ(mesh.num_elements(), c.cells) << c.name;
    }
    ASSERT_EQ(mesh.labels().size(), mesh.num_elements()) << c.name;
    if (c.material >= 0) {
      for (std::int32_t label : mesh.labels()) EXPECT_EQ(label, c.material) << c.name;
      continue;
    }
    // tet.geo: physical volume 11 is the half x < 1, 12 the half x > 1.
    for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
      Vec3 centre = Vec3::Zero();
      for (std::int32_t n : mesh.element_nodes(e)) centre += mesh.rest_nodes()[n] / 4.0;
      EXPECT_EQ(mesh.labels()[e], centre.x() < 1.0 ? 11 : 12) << "element " << e;
    }
  }
}

TEST(GmshMesh, PrismsAndTenNodeTetsComeOutInTheOrderOfGmshsOwnVtkExport) {
  for (const char* name : {"prism", "tet10"}) {
    const UnstructuredGrid ours = read_gmsh(kGmsh / fmt::format("{}_ascii.msh", name));
    const UnstructuredGrid gmsh = read_legacy_vtk(kGmsh / fmt::format("{}_gmsh.vtk", name));
    expect_same_cells(ours, gmsh, name);
  }
  // Gmsh meshes straight-sided 10-node tets: every mid-edge node at the middle of its VTK edge.
  const Mesh mesh = Mesh::from_grid(read_gmsh(kGmsh / "tet10_ascii.msh"), "tet10");
  ASSERT_EQ(mesh.element_type(), ElementType::Tet10);
  const auto x = mesh.rest_nodes();
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    const auto n = mesh.element_nodes(e);
    for (int k = 0; k < 6; ++k) {
      const auto& edge = Tet4::kEdges[static_cast<std::size_t>(k)];
      ASSERT_LT((x[n[4 + k]] - 0.5 * (x[n[edge[0]]] + x[n[edge[1]]])).norm(), 1e-12) << "element " << e;
    }
  }
}

// hybrid.geo: hexahedra beside prisms, tets above the hexahedra joined to them by Gmsh's pyramids.
TEST(GmshMesh, AGmshHybridMeshReadsAsOneConformingMixedMesh) {
  const UnstructuredGrid ascii = read_mesh_file(kGmsh / "hybrid_ascii.msh");
  expect_same_cells(ascii, read_mesh_file(kGmsh / "hybrid_binary.msh"), "hybrid binary");
  expect_same_cells(ascii, read_legacy_vtk(kGmsh / "hybrid_gmsh.vtk"), "Gmsh's VTK export");
  const Mesh mesh = Mesh::from_grid(ascii, "hybrid_ascii.msh");
  ASSERT_TRUE(mesh.is_mixed());
  EXPECT_EQ(describe_elements(mesh), "mixed elements (106 linear tets, 8 hexahedra, 28 wedges, 4 pyramids)");
  EXPECT_EQ(mesh.num_reoriented(), 0u);
  // Each physical volume holds its own types.
  std::map<std::pair<std::int32_t, ElementType>, int> per_material;
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) ++per_material[{mesh.labels()[e], mesh.element_type(e)}];
  const std::map<std::pair<std::int32_t, ElementType>, int> expected{{{1, ElementType::Hex8}, 8},
                                                                     {{2, ElementType::Wedge6}, 28},
                                                                     {{3, ElementType::Tet4}, 106},
                                                                     {{3, ElementType::Pyr5}, 4}};
  EXPECT_EQ(per_material, expected);
  // Conforming: the only boundary is the outside of the L-shaped block (2 x 1 x 1 and 1 x 1 x 1 on top).
  const double area = testing::boundary_area(mesh);
  EXPECT_NEAR(area, 2 * (2 * 1 + 2 * 1 + 1 * 1) + 4 * 1.0, 1e-9);
  // What warpslice writes of it, as .msh, .vtu and legacy .vtk, reads back cell for cell.
  const auto dir = testing::scratch_dir("gmsh_hybrid");
  const UnstructuredGrid grid = to_unstructured_grid(mesh);
  for (const char* name : {"hybrid.msh", "hybrid.vtu", "hybrid.vtk"}) {
    write_mesh_file(dir / name, grid);
    const UnstructuredGrid back = read_mesh_file(dir / name);
    expect_same_cells(back, grid, name);
    EXPECT_EQ(back.cell_data.at("material_id").values, grid.cell_data.at("material_id").values) << name;
  }
}

TEST(GmshMesh, Msh22ReadsAsMsh41) {
  const UnstructuredGrid v22 = read_gmsh(kGmsh / "tet_v22.msh");
  const UnstructuredGrid v41 = read_gmsh(kGmsh / "tet_ascii.msh");
  EXPECT_EQ(v22.num_cells(), v41.num_cells());
  EXPECT_EQ(v22.points.size(), v41.points.size());
  ASSERT_TRUE(v22.cell_data.contains("material_id"));
  std::map<int, int> count22, count41;
  for (double v : v22.cell_data.at("material_id").values) ++count22[static_cast<int>(v)];
  for (double v : v41.cell_data.at("material_id").values) ++count41[static_cast<int>(v)];
  EXPECT_EQ(count22, count41);
}

TEST(GmshMesh, WhatWarpsliceWritesReadsBackWithLabelsAndPointData) {
  const auto dir = testing::scratch_dir("gmsh_round_trip");
  const Mesh hexahedra = structured_hex_mesh({2, 2, 2}, Vec3(1.0, 2.0, 0.5), Vec3(-1, 0, 3));
  for (const Mesh& mesh : {hexahedra, wedge_mesh(hexahedra), pyramid_mesh(hexahedra),
                           mixed_box_mesh({3, 1, 2}, Vec3::Constant(1.0), Vec3::Zero()),
                           quadratic_tet_mesh(structured_tet_mesh({1, 2, 1}, Vec3::Constant(1.0), Vec3::Zero()))}) {
    UnstructuredGrid grid = to_unstructured_grid(mesh);
    DataArray& labels = grid.cell_data["material_id"];
    // Interleaved materials, 0 among them (written without a physical group).
    for (std::size_t c = 0; c < grid.num_cells(); ++c)
      labels.values.push_back(c % 3 == 0 ? 0.0 : c % 3 == 1 ? 9.0 : 4.0);
    DataArray& u = grid.point_data["displacement"];
    u.components = 3;
    for (std::size_t n = 0; n < grid.points.size(); ++n)
      u.values.insert(u.values.end(), {0.1 * double(n), -1.0 / 3.0, 1e-300});
    const auto path = dir / fmt::format("{}.msh", mesh.is_mixed() ? "mixed" : element_type_plural(mesh.element_type()));
    write_mesh_file(path, grid);
    const UnstructuredGrid back = read_mesh_file(path);
    // The same cells in the same order (element ids survive), with their labels.
    expect_same_cells(back, grid, describe_elements(mesh));
    EXPECT_EQ(back.cell_data.at("material_id").values, labels.values);
    ASSERT_TRUE(back.point_data.contains("displacement"));
    EXPECT_EQ(back.point_data.at("displacement").components, 3);
    EXPECT_EQ(back.point_data.at("displacement").values, u.values);
    EXPECT_EQ(Mesh::from_grid(back, path.string()).num_reoriented(), 0u);
  }
}

TEST(GmshMesh, BadFilesFailWithTheFileAndTheReason) {
  const auto dir = testing::scratch_dir("gmsh_bad");
  const std::string header = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  const std::string one_tet =
      "$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n"
      "$Elements\n1 1 1 1\n3 1 4 1\n1 1 2 3 4\n$EndElements\n";
  const auto write = [&](const std::string& name, const std::string& text) {
    write_file_atomically(dir / name, text);
    return dir / name;
  };
  // The well-formed one reads, without labels (no physical volumes).
  const UnstructuredGrid good = read_gmsh(write("good.msh", header + one_tet));
  EXPECT_EQ(good.num_cells(), 1u);
  EXPECT_FALSE(good.cell_data.contains("material_id"));
  const struct {
    const char* name;
    std::string text;
    const char* reason;
  } cases[] = {
      {"empty.msh", "", "not a Gmsh mesh"},
      {"vtk.msh", "# vtk DataFile Version 2.0\n", "not a Gmsh mesh"},
      {"v3.msh", "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n", "MSH version 3"},
      {"bin22.msh", "$MeshFormat\n2.2 1 8\n", "binary MSH 2.2"},
      {"no_elements.msh", header + one_tet.substr(0, one_tet.find("$Elements")), "$Nodes or $Elements is missing"},
      {"truncated.msh", header + one_tet.substr(0, one_tet.size() - 30), "more than the rest of the file holds"},
      {"unended.msh", header + one_tet.substr(0, one_tet.size() - 13), "$Elements does not end with $EndElements"},
      {"missing_node.msh",
       header + "$Nodes\n1 3 1 3\n3 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n" +
           one_tet.substr(one_tet.find("$Elements")),
       "refers to node 4"},
      {"twice.msh", header + "$Nodes\n1 2 1 2\n3 1 0 2\n1\n1\n0 0 0\n1 0 0\n$EndNodes\n", "node 1 is listed twice"},
      {"huge.msh", header + "$Nodes\n1 1999999999 1 1999999999\n3 1 0 1999999999\n1\n$EndNodes\n",
       "more than the rest of the file holds"},
      {"hex20.msh",
       header + one_tet.substr(0, one_tet.find("$Elements")) +
           "$Elements\n1 1 1 1\n3 1 17 1\n1 1 2 3 4\n$EndElements\n",
       "element type 17 (20-node volume element) is not supported"},
      {"surfaces.msh",
       header + one_tet.substr(0, one_tet.find("$Elements")) + "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 3\n$EndElements\n",
       "no volume elements"},
      {"open_section.msh", header + "$Comments\nno end\n", "$Comments has no $EndComments"},
      {"bad_number.msh", header + "$Nodes\n1 x 1 1\n$EndNodes\n", "must be a whole number"},
      {"unknown22.msh",
       "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n$Elements\n1\n1 92 0 1\n$EndElements\n",
       "element type 92, which warpslice does not know"},
      {"binary_cut.msh", std::string("$MeshFormat\n4.1 1 8\n\x01\x00\x00\x00\n$EndMeshFormat\n$Nodes\n\x01\x00", 49),
       "ends inside binary data"},
  };
  for (const auto& c : cases) {
    const auto path = write(c.name, c.text);
    testing::expect_error_mentions([&] { read_gmsh(path); }, {path.string(), c.reason});
  }
  // A cell Gmsh's volume elements do not cover cannot be written.
  UnstructuredGrid quad = good;
  quad.cell_types[0] = 9;
  testing::expect_error_mentions([&] { write_gmsh(dir / "quad.msh", quad); }, {"quad.msh", "VTK type 9"});
  EXPECT_FALSE(std::filesystem::exists(dir / "quad.msh"));
  // Nor a material Gmsh's physical tags cannot carry.
  UnstructuredGrid negative = good;
  negative.cell_data["material_id"].values = {-2.0};
  testing::expect_error_mentions([&] { write_gmsh(dir / "negative.msh", negative); },
                                 {"negative.msh", "material_id -2"});
  EXPECT_FALSE(std::filesystem::exists(dir / "negative.msh"));
}

}  // namespace
}  // namespace warpslice
