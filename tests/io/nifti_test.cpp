#include "warpslice/io/nifti.hpp"

#include <cstring>

#include <gtest/gtest.h>
#include <zlib.h>

#include "io_test_support.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/metaimage.hpp"
#include "warpslice/io/volume_file.hpp"

namespace warpslice {
namespace {

// A NIfTI-1 file packed field by field from the standard's header layout (348 bytes + 4 + data).
std::string nifti1_file(short datatype, short bitpix, const std::vector<char>& data, float slope, float inter,
                        const float srow[3][4], short sform_code) {
  std::string h(352, '\0');
  auto put = [&](std::size_t at, const auto& v) { std::memcpy(h.data() + at, &v, sizeof v); };
  put(0, 348);
  const short dim[8] = {3, 2, 3, 1, 1, 1, 1, 1};
  for (int k = 0; k < 8; ++k) put(40 + 2 * k, dim[k]);
  put(70, datatype);
  put(72, bitpix);
  const float pixdim[8] = {1, 2, 3, 4, 1, 1, 1, 1};
  for (int k = 0; k < 8; ++k) put(76 + 4 * k, pixdim[k]);
  put(108, 352.0f);  // vox_offset
  put(112, slope);
  put(116, inter);
  put(254, sform_code);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) put(280 + 16 * r + 4 * c, srow[r][c]);
  std::memcpy(h.data() + 344, "n+1\0", 4);
  return h + std::string(data.begin(), data.end());
}

TEST(Nifti, SformLandsInTheLpsFrame) {
  const auto dir = testing::scratch_dir("nifti");
  const float srow[3][4] = {{2, 0, 0, 10}, {0, 3, 0, -20}, {0, 0, 4, 30}};
  std::vector<char> data(6);
  for (int k = 0; k < 6; ++k) data[k] = static_cast<char>(10 * k);
  write_file_atomically(dir / "a.nii", nifti1_file(2, 8, data, 0, 0, srow, 1));
  const Volume v = read_volume(dir / "a.nii");
  EXPECT_EQ(v.type(), VoxelType::UInt8);
  EXPECT_EQ(v.geometry().size, (Index3{2, 3, 1}));
  // RAS (10, -20, 30) + index (1, 2, 0) -> RAS (12, -14, 30) -> LPS (-12, 14, 30).
  EXPECT_LT((v.geometry().world_from_index(Vec3(1, 2, 0)) - Vec3(-12, 14, 30)).norm(), 1e-9);
  EXPECT_EQ(v.value(1, 2, 0), 50.0f);
  // The same file gzip-compressed reads the same.
  const std::string raw = read_file(dir / "a.nii");
  gzFile gz = gzopen((dir / "a.nii.gz").c_str(), "wb");
  gzwrite(gz, raw.data(), static_cast<unsigned>(raw.size()));
  gzclose(gz);
  EXPECT_EQ(read_volume(dir / "a.nii.gz").voxels(), v.voxels());
}

TEST(Nifti, ScalingSlopeGivesFloatVoxels) {
  const auto dir = testing::scratch_dir("nifti");
  const float srow[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  std::vector<char> data(12);
  const short values[6] = {-3, 0, 1, 2, 100, -100};
  std::memcpy(data.data(), values, 12);
  write_file_atomically(dir / "s.nii", nifti1_file(4, 16, data, 0.5f, 10.0f, srow, 1));
  const Volume v = read_volume(dir / "s.nii");
  EXPECT_EQ(v.type(), VoxelType::Float32);
  EXPECT_FLOAT_EQ(v.value(0, 0, 0), 8.5f);
  EXPECT_FLOAT_EQ(v.value(0, 2, 0), 60.0f);
}

TEST(Nifti, MalformedFilesGiveErrorsNamingTheFile) {
  const auto dir = testing::scratch_dir("nifti");
  write_file_atomically(dir / "junk.nii", std::string(400, 'x'));
  testing::expect_error_mentions([&] { read_volume(dir / "junk.nii"); }, {"junk.nii", "not a readable NIfTI"});
  const float srow[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
  const std::string full = nifti1_file(16, 32, std::vector<char>(24), 0, 0, srow, 1);
  write_file_atomically(dir / "short.nii", full.substr(0, full.size() - 8));
  testing::expect_error_mentions([&] { read_volume(dir / "short.nii"); }, {"short.nii"});
  testing::expect_error_mentions([&] { read_volume(dir / "none.nii.gz"); }, {"none.nii.gz"});
}

TEST(Nifti, RealT1HeadFromMricronData) {
  const std::filesystem::path ch2 = "/usr/share/mricron/templates/ch2.nii.gz";
  if (!std::filesystem::exists(ch2)) GTEST_SKIP() << "mricron-data is not installed (scripts/setup.sh installs it)";
  const Volume v = read_nifti(ch2);
  EXPECT_EQ(v.geometry().size, (Index3{181, 217, 181}));
  EXPECT_NEAR(v.geometry().spacing[0], 1.0, 1e-6);
  // Read the sform straight from the gzip'd header and compare, converted to LPS.
  gzFile gz = gzopen(ch2.c_str(), "rb");
  std::vector<char> header(348);
  ASSERT_EQ(gzread(gz, header.data(), 348), 348);
  gzclose(gz);
  float srow[3][4];
  std::memcpy(srow, header.data() + 280, sizeof srow);
  const Vec3 ras(srow[0][3], srow[1][3], srow[2][3]);
  EXPECT_LT((v.geometry().origin - Vec3(-ras.x(), -ras.y(), ras.z())).norm(), 1e-4);
  const auto [lo, hi] = v.value_range();
  EXPECT_GT(hi, lo);
}

}  // namespace
}  // namespace warpslice
