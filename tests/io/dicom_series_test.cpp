#include "warpslice/io/dicom_series.hpp"

#include <functional>

#include <fmt/format.h>
#include <gdcmAttribute.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>
#include <gdcmReader.h>
#include <gdcmTrace.h>
#include <gdcmWriter.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "io_test_support.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/metaimage.hpp"
#include "warpslice/io/volume_file.hpp"

namespace warpslice {
namespace {

// A small oblique CT series: 6 columns x 5 rows, pixels 0.7 mm along a row and 0.9 mm down a
// column, stored as 12-bit unsigned values with RescaleIntercept -1024.
struct Series {
  int columns = 6, rows = 5;
  double column_step = 0.7, row_step = 0.9;  // index i (along a row), index j (down a column)
  // Row cosine, column cosine, normal. The normal (-0.10, -0.98, -0.18) points down every world
  // axis: sorting by any one coordinate instead of along it would reverse the stack.
  Mat3 axes = Eigen::AngleAxisd(2.0, Vec3(2, 1, -1).normalized()).toRotationMatrix();
  Vec3 origin{-120.5, 33.25, 80.75};
  std::vector<double> offsets{0, 1.25, 2.5, 3.75, 5, 6.25, 7.5};  // along the normal, mm
  double slope = 1, intercept = -1024;
  std::string series_uid = "1.2.826.0.1.3680043.9.7133.1.1";

  Vec3 position(std::size_t k) const { return origin + offsets[k] * axes.col(2); }
  // Stored values spread over the 12 bits, extremes included.
  std::uint16_t stored(int i, int j, std::size_t k) const {
    if (i == 0 && j == 0) return k % 2 ? 4095 : 0;
    return static_cast<std::uint16_t>((i * 613 + j * 977 + static_cast<int>(k) * 1409) % 4096);
  }
};

void write_slice(const std::filesystem::path& file, const Series& s, std::size_t k, const std::string& series_uid) {
  gdcm::Trace::WarningOff();  // the writer warns of the tags it is about to write
  gdcm::ImageWriter writer;
  gdcm::Image& image = writer.GetImage();
  image.SetNumberOfDimensions(2);
  image.SetDimension(0, static_cast<unsigned>(s.columns));
  image.SetDimension(1, static_cast<unsigned>(s.rows));
  gdcm::PixelFormat format(gdcm::PixelFormat::UINT16);
  format.SetBitsStored(12);
  format.SetHighBit(11);
  image.SetPixelFormat(format);
  image.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  const double spacing[3] = {s.column_step, s.row_step, 1.0};
  image.SetSpacing(spacing);
  const Vec3 p = s.position(k);
  // A 2-D image keeps two origin values unless the third is set on its own.
  for (unsigned a = 0; a < 3; ++a) image.SetOrigin(a, p[a]);
  const double cosines[6] = {s.axes(0, 0), s.axes(1, 0), s.axes(2, 0), s.axes(0, 1), s.axes(1, 1), s.axes(2, 1)};
  image.SetDirectionCosines(cosines);
  image.SetSlope(s.slope);
  image.SetIntercept(s.intercept);
  std::vector<std::uint16_t> pixels;
  for (int j = 0; j < s.rows; ++j)
    for (int i = 0; i < s.columns; ++i) pixels.push_back(s.stored(i, j, k));
  gdcm::DataElement pixel_data(gdcm::Tag(0x7fe0, 0x0010));
  pixel_data.SetByteValue(reinterpret_cast<const char*>(pixels.data()),
                          static_cast<std::uint32_t>(pixels.size() * sizeof(std::uint16_t)));
  image.SetDataElement(pixel_data);

  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  gdcm::Attribute<0x0008, 0x0016> ct_image_storage;
  ct_image_storage.SetValue("1.2.840.10008.5.1.4.1.1.2");
  ds.Replace(ct_image_storage.GetAsDataElement());
  gdcm::Attribute<0x0008, 0x0060> modality;
  modality.SetValue("CT");
  ds.Replace(modality.GetAsDataElement());
  gdcm::Attribute<0x0020, 0x000e> series;
  series.SetValue(series_uid);
  ds.Replace(series.GetAsDataElement());
  writer.SetFileName(file.c_str());
  ASSERT_TRUE(writer.Write()) << file;
}

// Files named in an order unrelated to the slices' order along the normal.
std::vector<std::filesystem::path> write_series(const std::filesystem::path& dir, const Series& s) {
  std::vector<std::filesystem::path> files;
  for (std::size_t k = 0; k < s.offsets.size(); ++k) {
    files.push_back(dir / fmt::format("IM{:04}", (k * 5 + 3) % 11));
    write_slice(files.back(), s, k, s.series_uid);
  }
  return files;
}

// Rewrites one file with its data set (or file meta group) changed by `edit`.
void edit_file(const std::filesystem::path& file, const std::function<void(gdcm::File&)>& edit) {
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  ASSERT_TRUE(reader.Read()) << file;
  edit(reader.GetFile());
  gdcm::Writer writer;
  writer.CheckFileMetaInformationOff();  // keep the file meta group as edited
  writer.SetFile(reader.GetFile());
  writer.SetFileName(file.c_str());
  ASSERT_TRUE(writer.Write()) << file;
}

// The volume the series was written from, in HU.
Volume expected_volume(const Series& s) {
  VolumeGeometry g;
  g.size = {s.columns, s.rows, static_cast<std::int64_t>(s.offsets.size())};
  g.spacing = Vec3(s.column_step, s.row_step, (s.offsets.back() - s.offsets.front()) / double(s.offsets.size() - 1));
  g.origin = s.position(0);
  g.direction = s.axes;
  std::vector<std::int16_t> hu;
  for (std::size_t k = 0; k < s.offsets.size(); ++k)
    for (int j = 0; j < s.rows; ++j)
      for (int i = 0; i < s.columns; ++i) hu.push_back(static_cast<std::int16_t>(s.stored(i, j, k) - 1024));
  return Volume(g, std::move(hu));
}

void expect_same_volume(const Volume& a, const Volume& b) {
  EXPECT_EQ(a.type(), b.type());
  EXPECT_EQ(a.geometry().size, b.geometry().size);
  EXPECT_LT((a.geometry().origin - b.geometry().origin).norm(), 1e-6);
  EXPECT_LT((a.geometry().spacing - b.geometry().spacing).norm(), 1e-6);
  EXPECT_LT((a.geometry().direction - b.geometry().direction).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(a.voxels(), b.voxels());
}

TEST(DicomSeries, ObliqueCtSeriesReadsAsTheVolumeItWasWrittenFrom) {
  const auto dir = testing::scratch_dir("dicom");
  const Series s;
  write_series(dir, s);
  write_file_atomically(dir / "README.txt", "Exported slices of one CT series.\n");
  const Volume expected = expected_volume(s);

  const Volume dicom = read_volume(dir);
  expect_same_volume(dicom, expected);
  EXPECT_EQ(dicom.value(0, 0, 0), -1024.0f);
  EXPECT_EQ(dicom.value(0, 0, 1), 3071.0f);
  // Index i steps along a row by PixelSpacing's second value: a corner lands where the writer put it.
  const Vec3 corner = s.position(6) + 5 * s.column_step * s.axes.col(0) + 4 * s.row_step * s.axes.col(1);
  EXPECT_LT((dicom.geometry().world_from_index(Vec3(5, 4, 6)) - corner).norm(), 1e-6);

  // The same volume through MetaImage lands in the same place with the same values.
  write_metaimage(dir / "reference.mha", expected);
  expect_same_volume(dicom, read_metaimage(dir / "reference.mha"));
}

TEST(DicomSeries, GapsJitteredByRoundingGiveTheMeanSpacing) {
  const auto dir = testing::scratch_dir("dicom");
  Series s;
  // Gaps of 1.25 mm off by up to 1.5 % from one slice to the next.
  const double jitter[6] = {1.015, 0.985, 1.01, 0.99, 1.015, 0.99};
  for (std::size_t k = 1; k < s.offsets.size(); ++k) s.offsets[k] = s.offsets[k - 1] + 1.25 * jitter[k - 1];
  write_series(dir, s);
  const Volume v = read_dicom_series(dir);
  EXPECT_NEAR(v.geometry().spacing[2], s.offsets.back() / 6, 1e-9);
  EXPECT_LT((v.geometry().origin - s.position(0)).norm(), 1e-6);
  expect_same_volume(v, expected_volume(s));
}

TEST(DicomSeries, MissingSliceIsRefusedNamingTheGap) {
  const auto dir = testing::scratch_dir("dicom");
  Series s;
  s.offsets.erase(s.offsets.begin() + 3);
  write_series(dir, s);
  const Vec3 normal = s.axes.col(2);
  const std::string around = fmt::format("{:.4f} and {:.4f}", s.position(2).dot(normal), s.position(3).dot(normal));
  testing::expect_error_mentions([&] { read_volume(dir); },
                                 {dir.string(), "gap of 2.5 mm", around, "1 slice looks missing"});
}

TEST(DicomSeries, SecondSeriesInTheFolderIsRefused) {
  const auto dir = testing::scratch_dir("dicom");
  const Series s;
  write_series(dir, s);
  write_slice(dir / "other", s, 2, "1.2.826.0.1.3680043.9.7133.1.2");
  testing::expect_error_mentions([&] { read_volume(dir); },
                                 {dir.string(), "not one series", "SeriesInstanceUID", "other"});
}

TEST(DicomSeries, TwoSlicesAtOnePositionAreRefused) {
  const auto dir = testing::scratch_dir("dicom");
  const Series s;
  write_series(dir, s);
  write_slice(dir / "again", s, 4, s.series_uid);
  testing::expect_error_mentions([&] { read_volume(dir); }, {dir.string(), "same position", "again"});
}

TEST(DicomSeries, GantryTiltedStackIsRefused) {
  const auto dir = testing::scratch_dir("dicom");
  Series s;
  s.origin = Vec3(0, 0, 0);
  // Slices drifting sideways by 0.2 mm per slice: a tilted stack, not one straight column.
  Series tilted = s;
  for (std::size_t k = 0; k < s.offsets.size(); ++k) {
    tilted.origin = s.axes.col(0) * 0.2 * double(k);
    write_slice(dir / fmt::format("IM{:04}", (k * 5 + 3) % 11), tilted, k, s.series_uid);
  }
  testing::expect_error_mentions([&] { read_volume(dir); }, {dir.string(), "sideways", "gantry tilt is not supported"});
}

TEST(DicomSeries, SliceWithoutPositionIsRefused) {
  const auto dir = testing::scratch_dir("dicom");
  const auto files = write_series(dir, Series{});
  edit_file(files[2], [](gdcm::File& f) { f.GetDataSet().Remove(gdcm::Tag(0x0020, 0x0032)); });
  testing::expect_error_mentions([&] { read_volume(dir); },
                                 {dir.string(), files[2].filename().string(), "ImagePositionPatient is missing"});
}

TEST(DicomSeries, MultiFrameFileIsRefused) {
  const auto dir = testing::scratch_dir("dicom");
  const auto files = write_series(dir, Series{});
  edit_file(files[1], [](gdcm::File& f) {
    gdcm::Attribute<0x0028, 0x0008> frames;
    frames.SetValue(2);
    f.GetDataSet().Replace(frames.GetAsDataElement());
  });
  testing::expect_error_mentions([&] { read_volume(dir); },
                                 {dir.string(), files[1].filename().string(), "multi-frame"});
}

TEST(DicomSeries, DicomdirBesideTheSlicesIsSkipped) {
  const auto dir = testing::scratch_dir("dicom");
  const Series s;
  const auto files = write_series(dir, s);
  // A DICOM file that indexes files rather than holding an image.
  std::filesystem::copy_file(files[0], dir / "DICOMDIR");
  edit_file(dir / "DICOMDIR", [](gdcm::File& f) {
    gdcm::Attribute<0x0002, 0x0002> media_storage;
    media_storage.SetValue("1.2.840.10008.1.3.10");
    f.GetHeader().Replace(media_storage.GetAsDataElement());
  });
  expect_same_volume(read_volume(dir), expected_volume(s));
}

TEST(DicomSeries, CompressedSlicesDecodeAndUndecodableOnesAreRefused) {
  const auto dir = testing::scratch_dir("dicom");
  const Series s;
  const auto files = write_series(dir, s);
  {
    gdcm::ImageReader reader;
    reader.SetFileName(files[2].c_str());
    ASSERT_TRUE(reader.Read());
    gdcm::ImageChangeTransferSyntax change;
    change.SetTransferSyntax(gdcm::TransferSyntax::RLELossless);
    change.SetInput(reader.GetImage());
    ASSERT_TRUE(change.Change());
    gdcm::ImageWriter writer;
    writer.SetFile(reader.GetFile());
    writer.SetImage(change.GetOutput());
    writer.SetFileName(files[2].c_str());
    ASSERT_TRUE(writer.Write());
  }
  expect_same_volume(read_volume(dir), expected_volume(s));
  // The same RLE fragments labelled MPEG-2, which GDCM has no decoder for. (Labelled JPEG-LS they
  // are refused too, but GDCM's JPEG-LS codec leaks its buffer on that path and LeakSanitizer
  // fails the test.)
  const char* mpeg2 = "1.2.840.10008.1.2.4.100";
  edit_file(files[2], [&](gdcm::File& f) {
    gdcm::Attribute<0x0002, 0x0010> transfer_syntax;
    transfer_syntax.SetValue(mpeg2);
    f.GetHeader().Replace(transfer_syntax.GetAsDataElement());
  });
  testing::expect_error_mentions([&] { read_volume(dir); },
                                 {dir.string(), files[2].filename().string(), mpeg2, "cannot be decoded"});
}

TEST(DicomSeries, FoldersWithoutDicomImagesAreRefused) {
  const auto dir = testing::scratch_dir("dicom");
  testing::expect_error_mentions([&] { read_volume(dir); }, {dir.string(), "no DICOM image files"});
  write_file_atomically(dir / "README", "not an image\n");
  write_file_atomically(dir / "noise.bin", std::string(4096, '\x5a'));
  write_file_atomically(dir / "empty", "");
  std::filesystem::create_directories(dir / "subfolder");
  testing::expect_error_mentions([&] { read_volume(dir); }, {dir.string(), "no DICOM image files", "3 files"});
  EXPECT_THROW(read_dicom_series(dir / "absent"), IoError);
}

TEST(DicomSeries, TruncatedFileIsAnInputError) {
  const auto dir = testing::scratch_dir("dicom");
  const Series s;
  const auto files = write_series(dir, s);
  const std::string whole = read_file(files[3]);
  // Cut inside the pixel data, then inside the header: both are errors naming the file.
  for (std::size_t keep : {whole.size() - 20, std::size_t{200}}) {
    write_file_atomically(files[3], whole.substr(0, keep));
    try {
      read_volume(dir);
      ADD_FAILURE() << "a file cut to " << keep << " bytes was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(files[3].filename().string()), std::string::npos) << e.what();
    }
  }
}

TEST(DicomSeries, FractionalRescaleSlopeGivesFloatVoxels) {
  const auto dir = testing::scratch_dir("dicom");
  Series s;
  s.slope = 0.5;
  s.intercept = -1000;
  write_series(dir, s);
  const Volume v = read_volume(dir);
  ASSERT_EQ(v.type(), VoxelType::Float32);
  const auto& values = std::get<std::vector<float>>(v.voxels());
  std::size_t at = 0;
  for (std::size_t k = 0; k < s.offsets.size(); ++k)
    for (int j = 0; j < s.rows; ++j)
      for (int i = 0; i < s.columns; ++i, ++at) ASSERT_EQ(values[at], float(s.stored(i, j, k) * 0.5 - 1000)) << at;
}

TEST(DicomSeries, SingleSliceNeedsAThirdSpacing) {
  const auto dir = testing::scratch_dir("dicom");
  Series s;
  s.offsets = {0};
  const auto files = write_series(dir, s);
  testing::expect_error_mentions([&] { read_volume(dir); }, {dir.string(), "one slice", "SliceThickness"});
  edit_file(files[0], [](gdcm::File& f) {
    gdcm::Attribute<0x0018, 0x0050> thickness;
    thickness.SetValue(2.5);
    f.GetDataSet().Replace(thickness.GetAsDataElement());
  });
  const Volume v = read_volume(dir);
  EXPECT_EQ(v.geometry().size, (Index3{s.columns, s.rows, 1}));
  EXPECT_DOUBLE_EQ(v.geometry().spacing[2], 2.5);
}

TEST(DicomSeries, WithoutRescalingTheStoredTypeIsKept) {
  const auto dir = testing::scratch_dir("dicom");
  Series s;
  s.intercept = 0;
  write_series(dir, s);
  const Volume v = read_volume(dir);
  ASSERT_EQ(v.type(), VoxelType::UInt16);
  EXPECT_EQ(v.value(2, 3, 4), float(s.stored(2, 3, 4)));
  EXPECT_EQ(v.value(0, 0, 1), 4095.0f);
}

}  // namespace
}  // namespace warpslice
