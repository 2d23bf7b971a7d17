#include "warpslice/io/image_file.hpp"

#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/metaimage.hpp"
#include "warpslice/io/plane_file.hpp"

namespace warpslice {
namespace {

ImagePlane plane_3x2() {
  ImagePlane p;
  p.origin = {1, 2, 3};
  p.u = {0, 1, 0};
  p.v = {0, 0, -1};
  p.spacing = {0.5, 0.25};
  p.size = {3, 2};
  return p;
}

TEST(ImageFiles, ExrHoldsFloatsExactlyAndPngMapsTheWindow) {
  const auto dir = testing::scratch_dir("images");
  const std::vector<float> v = {-1.5f, 0.0f, 3.25f, 100.0f, 255.0f, 1e-7f};
  write_image_file(dir / "a.exr", plane_3x2(), v);
  const FloatImage exr = read_exr(dir / "a.exr");
  EXPECT_EQ(exr.width, 3);
  EXPECT_EQ(exr.height, 2);
  EXPECT_EQ(exr.pixels, v);
  write_image_file(dir / "a.png", plane_3x2(), v, {0.0f, 200.0f});
  const GreyImage png = read_png(dir / "a.png");
  EXPECT_EQ(png.pixels, (std::vector<std::uint8_t>{0, 0, 4, 128, 255, 0}));
}

TEST(ImageFiles, MhaPlacesTheImageOnItsPlane) {
  const auto dir = testing::scratch_dir("images");
  const std::vector<float> v = {1, 2, 3, 4, 5, 6};
  write_image_file(dir / "a.mha", plane_3x2(), v);
  const Volume back = read_metaimage(dir / "a.mha");
  EXPECT_EQ(back.geometry().size, (Index3{3, 2, 1}));
  EXPECT_LT((back.geometry().world_from_index(Vec3(2, 1, 0)) - plane_3x2().pixel_centre(2, 1)).norm(), 1e-12);
  EXPECT_EQ(std::get<std::vector<float>>(back.voxels()), v);
}

TEST(ImageFiles, BadOutputsAreErrorsAndLeaveNothing) {
  const auto dir = testing::scratch_dir("images");
  const std::vector<float> v(6, 1.0f);
  testing::expect_error_mentions([&] { write_image_file(dir / "a.tiff", plane_3x2(), v); },
                                 {"a.tiff", "unknown image format"});
  testing::expect_error_mentions([&] { write_image_file(dir / "no" / "a.png", plane_3x2(), v); }, {"a.png"});
  testing::expect_error_mentions([&] { write_image_file(dir / "no" / "a.exr", plane_3x2(), v); }, {"a.exr"});
  testing::expect_error_mentions([&] { write_image_file(dir / "w.png", plane_3x2(), v, {5, 5}); }, {"w.png", "window"});
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(PlaneFiles, ParseValidateAndRoundTrip) {
  const ImagePlane p =
      parse_plane_json(R"({"origin":[1,2,3],"u":[0,1,0],"v":[0,0,-1],"spacing":[0.5,0.25],"size":[3,2]})", "p.json");
  EXPECT_EQ(p.pixel_centre(2, 1), plane_3x2().pixel_centre(2, 1));
  const ImagePlane back = parse_plane_json(plane_to_json(p), "back.json");
  EXPECT_EQ(back.origin, p.origin);
  EXPECT_EQ(back.size, p.size);
  const struct {
    const char* json;
    const char* message;
  } bad[] = {
      {R"({"origin":[1,2],"u":[1,0,0],"v":[0,1,0],"spacing":[1,1],"size":[2,2]})", "\"origin\" must be an array of 3"},
      {R"({"origin":[0,0,0],"u":[1,0,0],"v":[0.5,1,0],"spacing":[1,1],"size":[2,2]})", "unit vectors"},
      {R"({"origin":[0,0,0],"u":[1,0,0],"v":[0,1,0],"spacing":[1,-1],"size":[2,2]})", "spacing must be positive"},
      {R"({"origin":[0,0,0],"u":[1,0,0],"v":[0,1,0],"spacing":[1,1],"size":[2.5,2]})", "positive integers"},
      {R"({"origin":[0,0,0],"u":[1,0,0],"v":[0,1,0],"spacing":[1,1],"size":[2,2],"normal":[0,0,1]})",
       "unknown key \"normal\""},
      {R"({"origin":[0,0,0],"u":[1,0,0],"v":[0,1,0],"spacing":[1,1]})", "\"size\" is missing"},
      {R"({"origin":[0,0,"x"],"u":[1,0,0],"v":[0,1,0],"spacing":[1,1],"size":[2,2]})", "numbers only"},
      {R"({"origin":[0,0,0],"u":[1,0,0],"v":[0,1,0],"spacing":[1,1],"size":[100000,100000]})", "exceeds the limit"},
      {R"({"origin":[0,0,0)", "not valid JSON"},
  };
  for (const auto& b : bad)
    testing::expect_error_mentions([&] { parse_plane_json(b.json, "p.json"); }, {"p.json", b.message});
}

}  // namespace
}  // namespace warpslice
