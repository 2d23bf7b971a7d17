#include "warpslice/io/metaimage.hpp"

#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "io_test_support.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/volume_file.hpp"

namespace warpslice {
namespace {

VolumeGeometry oblique_geometry() {
  VolumeGeometry g;
  g.size = {5, 4, 3};
  g.spacing = {0.5, 0.75, 2.0};
  g.origin = {-10.25, 3.5, 7.0};
  g.direction = Eigen::AngleAxisd(0.3, Vec3(0.2, 1, 0.4).normalized()).toRotationMatrix();
  return g;
}

template <class T>
Volume ramp(const VolumeGeometry& g) {
  std::vector<T> v(static_cast<std::size_t>(g.num_voxels()));
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = static_cast<T>(k * 3 + 1);
  return Volume(g, std::move(v));
}

void expect_same(const Volume& a, const Volume& b) {
  EXPECT_EQ(a.type(), b.type());
  EXPECT_EQ(a.geometry().size, b.geometry().size);
  EXPECT_LT((a.geometry().spacing - b.geometry().spacing).norm(), 1e-15);
  EXPECT_LT((a.geometry().origin - b.geometry().origin).norm(), 1e-13);
  EXPECT_LT((a.geometry().direction - b.geometry().direction).norm(), 1e-15);
  EXPECT_EQ(a.voxels(), b.voxels());
}

TEST(MetaImage, RoundTripsEveryVoxelTypeInlineSeparateAndCompressed) {
  const auto dir = testing::scratch_dir("metaimage");
  const auto g = oblique_geometry();
  for (const Volume& v : {ramp<std::uint8_t>(g), ramp<std::int16_t>(g), ramp<std::uint16_t>(g), ramp<float>(g)})
    for (const char* name : {"v.mha", "v.mhd"})
      for (bool compress : {false, true}) {
        write_metaimage(dir / name, v, compress);
        expect_same(read_volume(dir / name), v);
      }
}

TEST(MetaImage, ReadsTheDirectionAsItsAxesInOrder) {
  // ITK lists TransformMatrix axis by axis: here index axis 0 points along world y.
  const auto dir = testing::scratch_dir("metaimage");
  const std::string header =
      "ObjectType = Image\nNDims = 3\nDimSize = 2 1 1\nElementSpacing = 2 1 1\nOffset = 1 2 3\n"
      "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n";
  write_file_atomically(dir / "axes.mha", header + std::string("\x05\x07", 2));
  const Volume v = read_metaimage(dir / "axes.mha");
  EXPECT_LT((v.geometry().world_from_index(Vec3(1, 0, 0)) - Vec3(1, 4, 3)).norm(), 1e-12);
  EXPECT_EQ(v.value(1, 0, 0), 7.0f);
}

TEST(MetaImage, ReadsBigEndianData) {
  const auto dir = testing::scratch_dir("metaimage");
  const std::string header =
      "NDims = 2\nDimSize = 2 1\nElementType = MET_SHORT\nBinaryDataByteOrderMSB = True\nElementDataFile = LOCAL\n";
  write_file_atomically(dir / "msb.mha", header + std::string("\x01\x02\xff\xfe", 4));
  const Volume v = read_metaimage(dir / "msb.mha");
  EXPECT_EQ(v.value(0, 0, 0), 258.0f);
  EXPECT_EQ(v.value(1, 0, 0), -2.0f);
}

TEST(MetaImage, MalformedFilesGiveErrorsNamingTheFile) {
  const auto dir = testing::scratch_dir("metaimage");
  const std::string good = "NDims = 3\nDimSize = 2 2 2\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
  const struct {
    const char* name;
    std::string content;
    const char* message;
  } cases[] = {
      {"truncated.mha", good + std::string(20, '\0'), "expected 32 bytes"},
      {"no_data_line.mha", "NDims = 3\nDimSize = 2 2 2\n", "no ElementDataFile"},
      {"bad_dims.mha", "NDims = 3\nDimSize = 2 2\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n",
       "DimSize must hold 3"},
      {"zero_size.mha", "NDims = 3\nDimSize = 2 0 2\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n",
       "size must be positive"},
      {"type.mha", "NDims = 3\nDimSize = 1 1 1\nElementType = MET_LONG\nElementDataFile = LOCAL\n",
       "MET_LONG is not supported"},
      {"garbage.mha", std::string("\x89PNG\r\n\x1a\n", 8), "not a MetaImage header line"},
      {"missing_raw.mhd", "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\nElementDataFile = nothere.raw\n",
       "nothere.raw"},
      {"bad_zlib.mha",
       "NDims = 3\nDimSize = 2 2 2\nElementType = MET_FLOAT\nCompressedData = True\nElementDataFile = LOCAL\nxxxx",
       "corrupt"},
      {"nan.mha", good + std::string("\0\0\xc0\x7f", 4) + std::string(28, '\0'), "not finite"},
  };
  for (const auto& c : cases) {
    write_file_atomically(dir / c.name, c.content);
    testing::expect_error_mentions([&] { read_volume(dir / c.name); }, {c.name, c.message});
  }
  testing::expect_error_mentions([&] { read_volume(dir / "absent.mha"); }, {"absent.mha"});
  testing::expect_error_mentions([&] { read_volume(dir / "v.tiff"); }, {"v.tiff", "unknown volume format"});
}

TEST(AtomicFile, AFailedWriteLeavesNoFile) {
  const auto dir = testing::scratch_dir("atomic");
  EXPECT_THROW(write_file_atomically(dir / "missing_folder" / "x.mha", "data"), IoError);
  {
    AtomicFile file(dir / "never.mha");
    std::ofstream(file.temporary_path()) << "partial";
  }  // destroyed without commit
  EXPECT_FALSE(std::filesystem::exists(dir / "never.mha"));
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace warpslice
