// The scene player and recorder on the demo phantom pressed by a linear probe: frames at the
// trajectory's times and the probe's image size, pressing moves the tissue the probe images, the
// recorder writes what "output" asks for, and a probe that misses the mesh is an error naming
// the frame.
#include "warpslice/scene/scene_player.hpp"

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/image_file.hpp"
#include "warpslice/scene/scene.hpp"
#include "warpslice/scene/scene_recorder.hpp"

namespace warpslice {
namespace {

std::string pressing_scene(const std::string& output) {
  return R"({"mesh": {"demo_phantom": {"max_volume": 3000}},
             "source": {"demo_phantom": {"spacing_mm": 0.6}},
             "model": {"type": "condensed-linear"},
             "probe": {"preset": "linear-38", "depth_mm": 50, "spacing_mm": 0.4},
             "trajectory": {"fps": 2, "keys": [
               {"t": 0, "centre": [30, 35, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
               {"t": 1, "centre": [30, 45, 84], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
               {"t": 2, "centre": [30, 55, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]})" +
         output + "}";
}

TEST(ScenePlayer, PlaysTheTrajectoryAndThePressMovesTheTissue) {
  ScenePlayer player(parse_scene_json(pressing_scene(""), "pressing.json"));
  ASSERT_EQ(player.num_frames(), 5u);  // 2 s at 2 frames a second, both ends
  EXPECT_EQ(player.frame_time(2), 1.0);
  const SceneFrame rest = player.render(0);
  ASSERT_NE(rest.image, nullptr);
  EXPECT_EQ(rest.image->plane.size[0], 95);  // 38 mm at 0.4 mm
  EXPECT_EQ(rest.image->plane.size[1], 126);
  const std::vector<std::uint8_t> first = rest.image->grey;
  EXPECT_GT(std::count_if(first.begin(), first.end(), [](std::uint8_t g) { return g > 0; }), 95 * 126 / 2);
  // At frame 2 the face is 6 mm into the phantom: nodes under it moved down by up to 6 mm.
  const SceneFrame pressed = player.render(2);
  EXPECT_GT(pressed.contact_nodes, 0u);
  double deepest = 0.0;
  for (std::size_t n = 0; n < player.mesh().num_nodes(); ++n)
    deepest = std::min(deepest, player.deformed_nodes()[n].z() - player.mesh().rest_nodes()[n].z());
  EXPECT_NEAR(deepest, -6.0, 1e-6);
  EXPECT_NE(pressed.image->grey, first);
  // Back at the surface the tissue is at rest again: the linear model has no memory.
  player.render(4);
  double largest = 0.0;
  for (std::size_t n = 0; n < player.mesh().num_nodes(); ++n)
    largest = std::max(largest, (player.deformed_nodes()[n] - player.mesh().rest_nodes()[n]).norm());
  EXPECT_LT(largest, 1e-9);
}

TEST(ScenePlayer, AProbeThatMissesTheMeshIsAnErrorNamingTheFrame) {
  const std::string far = R"({"mesh": {"demo_phantom": {"max_volume": 3000}},
             "source": {"demo_phantom": {"spacing_mm": 0.6}},
             "probe": {"preset": "linear-38", "depth_mm": 50, "spacing_mm": 0.4},
             "trajectory": {"fps": 1, "keys": [
               {"t": 0, "centre": [30, 45, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
               {"t": 1, "centre": [30, 45, 500], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]}})";
  testing::expect_error_mentions([&] { ScenePlayer player(parse_scene_json(far, "far.json")); },
                                 {"far.json", "frame 1"});
}

TEST(SceneRecorder, WritesTheFramesSequenceAndContactSheetTheOutputAsksFor) {
  const auto dir = testing::scratch_dir("scene_recorder");
  const Scene scene =
      parse_scene_json(pressing_scene(R"(, "output": {"folder": "frames", "mha": "sequence.mha", "element_ids": true,
                                     "contact_sheet": "sheet.png"})"),
                       dir / "pressing.json");
  const SceneRecording recording = record_scene(scene, 3);
  EXPECT_EQ(recording.frames, 3u);
  EXPECT_GT(recording.most_contact_nodes, 0u);
  for (int k = 0; k < 3; ++k) {
    const GreyImage frame = read_png(dir / "frames" / ("frame_000" + std::to_string(k) + ".png"));
    EXPECT_EQ(frame.width, 95);
    EXPECT_EQ(frame.height, 126);
    EXPECT_TRUE(std::filesystem::exists(dir / "frames" / ("frame_000" + std::to_string(k) + "_ids.mha")));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "frames" / "frame_0003.png"));
  const std::string sequence = read_file(dir / "frames" / "sequence.mha");
  EXPECT_NE(sequence.find("DimSize = 95 126 3\n"), std::string::npos);
  EXPECT_NE(sequence.find("Seq_Frame0002_ImageToReferenceTransform = "), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "sheet.png"));
  // Every frame file the recorder wrote is whole: nothing temporary is left beside them.
  for (const auto& e : std::filesystem::directory_iterator(dir / "frames"))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace warpslice
