#include <fmt/format.h>
#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "test_meshes.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/tetgen_files.hpp"
#include "warpslice/io/vtk_unstructured_grid.hpp"

namespace warpslice {
namespace {

const std::filesystem::path kData = WARPSLICE_TEST_DATA;

// The fixture every file in tests/data holds (see scripts/make_io_fixtures.py).
void expect_fixture(const UnstructuredGrid& g, const std::string& name) {
  SCOPED_TRACE(name);
  ASSERT_EQ(g.points.size(), 5u);
  EXPECT_EQ(g.points[4], Vec3(1, 1, 1.5));
  ASSERT_EQ(g.num_cells(), 2u);
  EXPECT_EQ(g.cell_types, (std::vector<std::uint8_t>{10, 10}));
  EXPECT_EQ(g.cell_offsets, (std::vector<std::int64_t>{0, 4, 8}));
  EXPECT_EQ(g.connectivity, (std::vector<std::int64_t>{0, 1, 2, 3, 1, 2, 3, 4}));
  ASSERT_TRUE(g.point_data.contains("displacement"));
  const DataArray& u = g.point_data.at("displacement");
  ASSERT_EQ(u.components, 3);
  ASSERT_EQ(u.values.size(), 15u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(u.values[3 * i], 0.1 * i);
    EXPECT_DOUBLE_EQ(u.values[3 * i + 1], -0.05 * i);
    EXPECT_DOUBLE_EQ(u.values[3 * i + 2], 0.02 * i * i);
  }
  ASSERT_TRUE(g.cell_data.contains("material_id"));
  EXPECT_EQ(g.cell_data.at("material_id").values, (std::vector<double>{3, 7}));
  const Mesh mesh = Mesh::from_grid(g, name);
  EXPECT_EQ(mesh.labels()[1], 7);
}

TEST(MeshFiles, ReadWhatMeshioAndTheVtkFormatDocumentWrite) {
  for (const char* name : {"meshio_binary_zlib.vtu", "meshio_binary_raw.vtu", "meshio_ascii.vtu", "meshio_binary.vtk",
                           "meshio_ascii.vtk", "hand_appended_raw.vtu", "hand_appended_raw_zlib.vtu",
                           "hand_appended_base64.vtu", "hand_appended_base64_zlib.vtu"})
    expect_fixture(read_mesh_file(kData / name), name);
}

TEST(MeshFiles, RoundTripEveryEncoding) {
  const auto dir = testing::scratch_dir("meshio");
  const UnstructuredGrid g = read_mesh_file(kData / "meshio_ascii.vtu");
  const VtuWriteOptions options[] = {{VtuEncoding::Ascii, false, false},   {VtuEncoding::Binary, false, false},
                                     {VtuEncoding::Binary, true, false},   {VtuEncoding::Appended, false, false},
                                     {VtuEncoding::Appended, true, false}, {VtuEncoding::Appended, false, true},
                                     {VtuEncoding::Appended, true, true}};
  for (const auto& o : options) {
    write_vtu(dir / "m.vtu", g, o);
    expect_fixture(read_vtu(dir / "m.vtu"),
                   fmt::format("encoding {} compress {} base64 {}", int(o.encoding), o.compress, o.base64_appended));
  }
  write_mesh_file(dir / "m.vtk", g);
  expect_fixture(read_mesh_file(dir / "m.vtk"), "legacy");
}

TEST(MeshFiles, LargeCompressedArraysSpanSeveralBlocks) {
  const auto dir = testing::scratch_dir("meshio");
  const UnstructuredGrid g = to_unstructured_grid(testing::box_mesh(12, 12, 12));
  write_vtu(dir / "big.vtu", g, {VtuEncoding::Appended, true, false});
  const UnstructuredGrid back = read_vtu(dir / "big.vtu");
  EXPECT_EQ(back.points, g.points);
  EXPECT_EQ(back.connectivity, g.connectivity);
}

TEST(MeshFiles, TetgenNodeAndEleFilesWithOneBasedIdsAndRegions) {
  const auto dir = testing::scratch_dir("tetgen");
  write_file_atomically(dir / "m.node", "# points\n5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 1 1.5\n");
  write_file_atomically(dir / "m.ele", "2 4 1\n1 1 2 3 4 3\n2 2 3 4 5 7  # region 7\n");
  UnstructuredGrid g = read_mesh_file(dir / "m.ele");
  g.point_data["displacement"] = read_mesh_file(kData / "meshio_ascii.vtu").point_data.at("displacement");
  expect_fixture(g, "tetgen");
}

TEST(MeshFiles, MalformedFilesGiveErrorsNamingTheFileAndTheFault) {
  const auto dir = testing::scratch_dir("badmesh");
  const std::string fixture = read_file(kData / "meshio_ascii.vtu");
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = fixture;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  const struct {
    const char* name;
    std::string content;
    const char* message;
  } cases[] = {
      {"not_xml.vtu", "hello", "not valid XML"},
      {"image.vtu", replaced("UnstructuredGrid\"", "ImageData\""), "expected \"UnstructuredGrid\""},
      {"short_points.vtu", replaced("NumberOfPoints=\"5\"", "NumberOfPoints=\"6\""), "expected 18 values"},
      {"no_cells.vtu", replaced("Name=\"types\"", "Name=\"kinds\""), "connectivity, offsets and types"},
      {"lz4.vtu", replaced("byte_order", "compressor=\"vtkLZ4DataCompressor\" byte_order"), "vtkLZ4DataCompressor"},
      {"truncated.vtu", fixture.substr(0, fixture.size() / 2), "not valid XML"},
      {"bad.vtk", "# vtk DataFile Version 4.2\nt\nASCII\nDATASET POLYDATA\n", "UNSTRUCTURED_GRID"},
      {"short.vtk", "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n0 0 0 1 1\n",
       "holds at most 6"},
      {"m.node", "2 3 0 0\n0 0 0 0\n", "announces 2 points"},
  };
  for (const auto& c : cases) {
    write_file_atomically(dir / c.name, c.content);
    testing::expect_error_mentions([&] { read_mesh_file(dir / c.name); }, {c.name, c.message});
  }
  // Valid files whose mesh is not: index out of range, wrong cell type.
  UnstructuredGrid g = read_mesh_file(kData / "meshio_ascii.vtu");
  g.connectivity[5] = 9;
  testing::expect_error_mentions([&] { Mesh::from_grid(g, "m.vtu"); }, {"m.vtu", "point 9"});
  g = read_mesh_file(kData / "meshio_ascii.vtu");
  g.cell_types[0] = 13;  // a wedge
  testing::expect_error_mentions([&] { Mesh::from_grid(g, "m.vtu"); }, {"m.vtu", "VTK type 13"});
  testing::expect_error_mentions([&] { read_mesh_file(dir / "x.stl"); }, {"x.stl", "unknown mesh format"});
}

}  // namespace
}  // namespace warpslice
