// Closed surfaces in every format OpenMesh reads for us, and the checks that keep a surface that
// cannot bound a volume away from the mesher.
#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "surface_fixtures.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/meshing/surface_file.hpp"

namespace warpslice {
namespace {

std::string error_of(const std::filesystem::path& path) {
  try {
    read_surface_file(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SurfaceFile, ReadsTheCubeFromEveryFormat) {
  const auto dir = testing::scratch_dir("surfaces");
  const testing::PolygonSoup cube = testing::cube_soup(2.0);
  const std::vector<std::pair<std::string, std::string>> files = {{"cube.off", testing::off_text(cube)},
                                                                  {"cube.obj", testing::obj_text(cube)},
                                                                  {"cube.ply", testing::ply_text(cube)},
                                                                  {"cube.stl", testing::stl_ascii_text(cube)},
                                                                  {"cube_binary.stl", testing::stl_binary_bytes(cube)},
                                                                  {"CUBE.OFF", testing::off_text(cube)}};
  for (const auto& [name, text] : files) {
    testing::write_text(dir / name, text);
    const TriangleSurface s = read_surface_file(dir / name);
    EXPECT_EQ(s.points.size(), 8u) << name;  // STL's repeated corners are merged
    EXPECT_EQ(s.triangles.size(), 12u) << name;
    EXPECT_NEAR(enclosed_volume(s), 8.0, 1e-12) << name;
    EXPECT_EQ(s.source, (dir / name).string());
  }
}

TEST(SurfaceFile, SurfacesThatCannotBoundAVolumeAreErrorsNamingFileAndPlace) {
  const auto dir = testing::scratch_dir("bad_surfaces");
  testing::PolygonSoup open = testing::cube_soup();
  open.faces.pop_back();
  testing::PolygonSoup flipped = testing::cube_soup();
  std::reverse(flipped.faces[2].begin(), flipped.faces[2].end());
  testing::PolygonSoup flat = testing::cube_soup();
  flat.points[6] = flat.points[7] = Vec3(1, 1, 0);  // the top collapses: its triangles have no area
  testing::PolygonSoup far = testing::cube_soup();
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"open.off", testing::off_text(open), "not closed"},
      {"flipped.obj", testing::obj_text(flipped), "oriented against their neighbours"},
      {"flat.off", testing::off_text(flat), "no area"},
      {"nan.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\nnan 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n",
       "line 6: the vertex's x coordinate \"nan\" is not a finite number"},
      {"garbage.ply", "this is not a ply file\n", "not a PLY file"},
      {"empty.stl", "", "at least 84 bytes"},
      {"cube.step", testing::off_text(far), "unknown surface format"}};
  for (const auto& [name, text, expected] : cases) {
    testing::write_text(dir / name, text);
    const std::string message = error_of(dir / name);
    EXPECT_NE(message.find(expected), std::string::npos) << name << ": " << message;
    EXPECT_NE(message.find(name), std::string::npos) << name << ": " << message;
  }
  EXPECT_NE(error_of(dir / "missing.stl").find("missing.stl"), std::string::npos);
}

}  // namespace
}  // namespace warpslice
