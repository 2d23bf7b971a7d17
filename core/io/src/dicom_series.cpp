#include "warpslice/io/dicom_series.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gdcmDataSet.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>

#include "dicom_file_layout.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice {
namespace {

// Rows x Columns x slices above this is refused before anything is allocated: 2^31 voxels is
// 8 GiB as float32, far past any CT or MR series (512 x 512 x 4000 is 2^30). VolumeGeometry's own
// 2^40 bound only keeps index arithmetic in range; it is no allocation guard.
constexpr std::int64_t kMaxSeriesVoxels = std::int64_t{1} << 31;
// Scanners write ImageOrientationPatient to 5 or 6 decimals; beyond this two slices are tilted
// against each other and cannot share a grid.
constexpr double kOrientationTolerance = 1e-4;
// Slice gaps: the volume puts slice k at first + k * mean gap (mean = first to last over n - 1),
// not at its recorded position. Neighbouring gaps of a real series differ by the rounding of
// ImagePositionPatient (1-2 %), so each gap may differ from the mean by 5 %.
constexpr double kGapTolerance = 0.05;
// That per-gap bound alone would let errors add up along the stack (half the gaps 5 % long, then
// half 5 % short puts the middle slice (n - 1)/2 * 5 % of a gap off), so each slice's distance
// from its place on the regular grid is bounded too: the largest position error the mean spacing
// implies is a tenth of the mean gap (0.125 mm for 1.25 mm slices).
constexpr double kGridTolerance = 0.1;
// A slice's position may leave the stack's axis by this many (smaller) pixel spacings.
constexpr double kAxisTolerance = 0.1;
// Closer than this along the normal (mm), two slices are at the same position.
constexpr double kSamePosition = 1e-3;

const gdcm::Tag kMediaStorageSopClass(0x0002, 0x0002);
const gdcm::Tag kTransferSyntax(0x0002, 0x0010);
const gdcm::Tag kSopClass(0x0008, 0x0016);
const gdcm::Tag kSliceThickness(0x0018, 0x0050);
const gdcm::Tag kSpacingBetweenSlices(0x0018, 0x0088);
const gdcm::Tag kSeriesInstanceUid(0x0020, 0x000e);
const gdcm::Tag kImagePosition(0x0020, 0x0032);
const gdcm::Tag kImageOrientation(0x0020, 0x0037);
const gdcm::Tag kSamplesPerPixel(0x0028, 0x0002);
const gdcm::Tag kPhotometricInterpretation(0x0028, 0x0004);
const gdcm::Tag kNumberOfFrames(0x0028, 0x0008);
const gdcm::Tag kRows(0x0028, 0x0010);
const gdcm::Tag kColumns(0x0028, 0x0011);
const gdcm::Tag kPixelSpacing(0x0028, 0x0030);
const gdcm::Tag kBitsAllocated(0x0028, 0x0100);
const gdcm::Tag kBitsStored(0x0028, 0x0101);
const gdcm::Tag kHighBit(0x0028, 0x0102);
const gdcm::Tag kPixelRepresentation(0x0028, 0x0103);
const gdcm::Tag kRescaleIntercept(0x0028, 0x1052);
const gdcm::Tag kRescaleSlope(0x0028, 0x1053);
const gdcm::Tag kPixelData(0x7fe0, 0x0010);
constexpr const char* kDicomDirSopClass = "1.2.840.10008.1.3.10";

// GDCM reports through global flags and streams, and the library never prints: its messages are
// switched off while a series is read. The flags are process-wide, so reads take turns (a series
// loads in well under a second).
class GdcmMessagesOff {
 public:
  GdcmMessagesOff()
      : m_lock(mutex()),
        m_debug(gdcm::Trace::GetDebugFlag()),
        m_warning(gdcm::Trace::GetWarningFlag()),
        m_error(gdcm::Trace::GetErrorFlag()) {
    gdcm::Trace::SetDebug(false);
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
  }
  ~GdcmMessagesOff() {
    gdcm::Trace::SetDebug(m_debug);
    gdcm::Trace::SetWarning(m_warning);
    gdcm::Trace::SetError(m_error);
  }
  GdcmMessagesOff(const GdcmMessagesOff&) = delete;
  GdcmMessagesOff& operator=(const GdcmMessagesOff&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> m_lock;
  bool m_debug, m_warning, m_error;
};

// What one slice's header says, checked for itself; consistency across slices is checked later.
struct SliceHeader {
  std::filesystem::path file;
  std::string series_uid;
  std::array<double, 6> orientation{};  // row cosine, then column cosine
  Vec3 position{0, 0, 0};
  std::array<double, 2> pixel_spacing{};  // DICOM order: [between rows, between columns]
  std::uint16_t rows = 0, columns = 0;
  std::uint16_t bits_allocated = 0, bits_stored = 0, pixel_representation = 0;
  double slope = 1, intercept = 0;
  std::optional<double> spacing_between_slices, slice_thickness;
  double along_normal = 0;  // position projected on the slice normal, once that is known
};

std::string trimmed(std::string s) {
  const auto keep = s.find_last_not_of(std::string(" \0", 2));
  s.erase(keep == std::string::npos ? 0 : keep + 1);
  return s.substr(std::min(s.size(), s.find_first_not_of(' ')));
}

std::optional<std::string> text_value(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
  if (!ds.FindDataElement(tag)) return std::nullopt;
  const gdcm::ByteValue* value = ds.GetDataElement(tag).GetByteValue();
  if (!value || value->GetLength() == 0) return std::nullopt;
  return trimmed(std::string(value->GetPointer(), value->GetLength()));
}

// US values are in host order in memory: GDCM swaps big-endian data sets while reading.
std::optional<std::uint16_t> us_value(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
  if (!ds.FindDataElement(tag)) return std::nullopt;
  const gdcm::ByteValue* value = ds.GetDataElement(tag).GetByteValue();
  if (!value || value->GetLength() < 2) return std::nullopt;
  std::uint16_t v;
  std::memcpy(&v, value->GetPointer(), sizeof v);
  return v;
}

// A decimal string (DS or IS) with backslash-separated values; nullopt when absent or empty.
std::optional<std::vector<double>> decimals(const gdcm::DataSet& ds, const gdcm::Tag& tag, const char* name,
                                            const std::string& where) {
  const auto text = text_value(ds, tag);
  if (!text || text->empty()) return std::nullopt;
  std::vector<double> values;
  std::size_t at = 0;
  while (at <= text->size()) {
    const auto end = std::min(text->find('\\', at), text->size());
    std::string item = trimmed(text->substr(at, end - at));
    if (!item.empty() && item[0] == '+') item.erase(0, 1);
    double v = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() || !std::isfinite(v))
      throw InputError(fmt::format("{}: {} \"{}\" is not a list of finite numbers", where, name, *text));
    values.push_back(v);
    at = end + 1;
  }
  return values;
}

std::vector<double> required_decimals(const gdcm::DataSet& ds, const gdcm::Tag& tag, const char* name,
                                      std::size_t count, const std::string& where) {
  const auto values = decimals(ds, tag, name, where);
  if (!values) throw InputError(fmt::format("{}: {} is missing; a slice of a 3-D series needs it", where, name));
  if (values->size() != count)
    throw InputError(fmt::format("{}: {} must hold {} numbers, got {}", where, name, count, values->size()));
  return *values;
}

std::optional<double> optional_decimal(const gdcm::DataSet& ds, const gdcm::Tag& tag, const char* name,
                                       const std::string& where) {
  const auto values = decimals(ds, tag, name, where);
  if (!values) return std::nullopt;
  if (values->size() != 1)
    throw InputError(fmt::format("{}: {} must hold one number, got {}", where, name, values->size()));
  return (*values)[0];
}

std::uint16_t required_us(const gdcm::DataSet& ds, const gdcm::Tag& tag, const char* name, const std::string& where) {
  const auto v = us_value(ds, tag);
  if (!v) throw InputError(fmt::format("{}: {} is missing; not an image", where, name));
  return *v;
}

// The header of one file, or nullopt for a file to skip. A folder of slices often holds files that
// are not DICOM at all (a README, an index, .DS_Store: no "DICM" after the 128-byte preamble) and
// DICOMDIR (DICOM, but an index of files, not an image): those are skipped without a word.
// Anything else that is DICOM must be a usable slice: a DICOM file that cannot be read is an error,
// not skipped, so that a broken slice cannot silently leave a hole or shorten the volume.
std::optional<SliceHeader> read_slice_header(const std::filesystem::path& file, const std::string& folder) {
  const std::string where = fmt::format("{}: file {}", folder, file.filename().string());
  switch (io_detail::dicom_file_start(file)) {
    case io_detail::DicomFileStart::NotDicom: return std::nullopt;
    case io_detail::DicomFileStart::RawDataSet:
      throw InputError(
          fmt::format("{}: a DICOM data set without the preamble and file meta group of a DICOM file "
                      "(ACR-NEMA style) is not supported",
                      where));
    case io_detail::DicomFileStart::Part10: break;
  }
  if (const std::string problem = io_detail::file_meta_problem(file); !problem.empty())
    throw InputError(fmt::format("{}: {}", where, problem));
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  bool parsed = false;
  try {
    // Skipping Pixel Data leaves the stream where its value starts, for pixel_data_problem.
    parsed = reader.ReadUpToTag(kPixelData, {kPixelData});
  } catch (const std::exception&) {
    parsed = false;
  }
  if (!parsed) throw InputError(fmt::format("{}: its DICOM header cannot be parsed (truncated or corrupt)", where));
  const std::uint64_t pixel_value_offset = reader.GetStreamCurrentPosition();
  const gdcm::FileMetaInformation& meta = reader.GetFile().GetHeader();
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const std::string sop_class =
      text_value(meta, kMediaStorageSopClass).value_or(text_value(ds, kSopClass).value_or(""));
  if (sop_class == kDicomDirSopClass) return std::nullopt;

  SliceHeader h;
  h.file = file;
  h.series_uid = text_value(ds, kSeriesInstanceUid).value_or("");
  if (const auto frames = decimals(ds, kNumberOfFrames, "NumberOfFrames", where); frames && (*frames)[0] > 1)
    throw InputError(
        fmt::format("{}: a multi-frame file ({} frames) is not supported; give a series of one file "
                    "per slice",
                    where, (*frames)[0]));
  if (const auto samples = us_value(ds, kSamplesPerPixel); samples && *samples != 1)
    throw InputError(fmt::format("{}: {} samples per pixel (colour); a volume has one", where, *samples));
  // MONOCHROME1 only displays inverted; its values are as physical as MONOCHROME2's.
  if (const auto photometric = text_value(ds, kPhotometricInterpretation);
      photometric && *photometric != "MONOCHROME2" && *photometric != "MONOCHROME1")
    throw InputError(fmt::format("{}: PhotometricInterpretation {} is not a grey-scale image", where, *photometric));
  h.rows = required_us(ds, kRows, "Rows", where);
  h.columns = required_us(ds, kColumns, "Columns", where);
  if (h.rows == 0 || h.columns == 0)
    throw InputError(fmt::format("{}: {} rows x {} columns is empty", where, h.rows, h.columns));
  h.bits_allocated = required_us(ds, kBitsAllocated, "BitsAllocated", where);
  h.bits_stored = us_value(ds, kBitsStored).value_or(h.bits_allocated);
  const std::uint16_t high_bit = us_value(ds, kHighBit).value_or(static_cast<std::uint16_t>(h.bits_stored - 1));
  h.pixel_representation = us_value(ds, kPixelRepresentation).value_or(0);
  if (h.bits_allocated != 8 && h.bits_allocated != 16 && h.bits_allocated != 32)
    throw InputError(fmt::format("{}: BitsAllocated {} is not supported (8, 16 or 32)", where, h.bits_allocated));
  if (h.bits_stored == 0 || h.bits_stored > h.bits_allocated || high_bit != h.bits_stored - 1)
    throw InputError(
        fmt::format("{}: BitsStored {} with HighBit {} in BitsAllocated {} is not supported (HighBit "
                    "must be BitsStored - 1)",
                    where, h.bits_stored, high_bit, h.bits_allocated));
  if (h.pixel_representation > 1)
    throw InputError(fmt::format("{}: PixelRepresentation {} must be 0 or 1", where, h.pixel_representation));

  const auto position = required_decimals(ds, kImagePosition, "ImagePositionPatient", 3, where);
  h.position = Vec3(position[0], position[1], position[2]);
  const auto orientation = required_decimals(ds, kImageOrientation, "ImageOrientationPatient", 6, where);
  std::copy(orientation.begin(), orientation.end(), h.orientation.begin());
  const auto spacing = required_decimals(ds, kPixelSpacing, "PixelSpacing", 2, where);
  if (!(spacing[0] > 0) || !(spacing[1] > 0))
    throw InputError(fmt::format("{}: PixelSpacing must be positive, got {} \\ {}", where, spacing[0], spacing[1]));
  h.pixel_spacing = {spacing[0], spacing[1]};
  h.slope = optional_decimal(ds, kRescaleSlope, "RescaleSlope", where).value_or(1.0);
  h.intercept = optional_decimal(ds, kRescaleIntercept, "RescaleIntercept", where).value_or(0.0);
  if (h.slope == 0) throw InputError(fmt::format("{}: RescaleSlope is 0", where));
  // Only a series of one slice needs these: a malformed one is as good as none.
  try {
    h.spacing_between_slices = optional_decimal(ds, kSpacingBetweenSlices, "SpacingBetweenSlices", where);
  } catch (const InputError&) {
  }
  try {
    h.slice_thickness = optional_decimal(ds, kSliceThickness, "SliceThickness", where);
  } catch (const InputError&) {
  }

  const gdcm::TransferSyntax& syntax = meta.GetDataSetTransferSyntax();
  if (!syntax.IsValid())
    throw InputError(fmt::format("{}: transfer syntax {} is unknown to GDCM", where,
                                 text_value(meta, kTransferSyntax).value_or("(none)")));
  // A deflated data set has no byte offsets to check; its inflation fails on a cut file.
  if (!syntax.IsEncoded()) {
    const std::string problem = io_detail::pixel_data_problem(
        file, pixel_value_offset, syntax.IsExplicit(), syntax.GetSwapCode() == gdcm::SwapCode::BigEndian,
        std::uint64_t{h.rows} * h.columns * (h.bits_allocated / 8));
    if (!problem.empty()) throw InputError(fmt::format("{}: {}", where, problem));
  }
  return h;
}

std::string file_name(const SliceHeader& h) { return h.file.filename().string(); }

// Every slice must share the first one's series, grid and pixel format.
void check_one_series(const std::vector<SliceHeader>& slices, const std::string& folder) {
  const SliceHeader& first = slices.front();
  for (const SliceHeader& s : slices) {
    auto refuse = [&](const std::string& what, const std::string& a, const std::string& b) {
      throw InputError(fmt::format("{}: not one series: {} differs between {} ({}) and {} ({})", folder, what,
                                   file_name(first), a, file_name(s), b));
    };
    if (s.series_uid != first.series_uid) refuse("SeriesInstanceUID", first.series_uid, s.series_uid);
    for (int c = 0; c < 6; ++c)
      if (std::abs(s.orientation[c] - first.orientation[c]) > kOrientationTolerance)
        refuse("ImageOrientationPatient", fmt::format("{}", fmt::join(first.orientation, "\\")),
               fmt::format("{}", fmt::join(s.orientation, "\\")));
    if (s.rows != first.rows || s.columns != first.columns)
      refuse("Rows x Columns", fmt::format("{} x {}", first.rows, first.columns),
             fmt::format("{} x {}", s.rows, s.columns));
    for (int c = 0; c < 2; ++c)
      if (std::abs(s.pixel_spacing[c] - first.pixel_spacing[c]) > 1e-6 * first.pixel_spacing[c])
        refuse("PixelSpacing", fmt::format("{}", fmt::join(first.pixel_spacing, "\\")),
               fmt::format("{}", fmt::join(s.pixel_spacing, "\\")));
    if (s.bits_allocated != first.bits_allocated || s.bits_stored != first.bits_stored ||
        s.pixel_representation != first.pixel_representation)
      refuse("the pixel format (BitsAllocated/BitsStored/PixelRepresentation)",
             fmt::format("{}/{}/{}", first.bits_allocated, first.bits_stored, first.pixel_representation),
             fmt::format("{}/{}/{}", s.bits_allocated, s.bits_stored, s.pixel_representation));
  }
}

// Row and column cosines from ImageOrientationPatient, checked to be unit and orthogonal.
Mat3 slice_axes(const SliceHeader& first, const std::string& folder) {
  const auto& o = first.orientation;
  const Vec3 row(o[0], o[1], o[2]);
  const Vec3 column(o[3], o[4], o[5]);
  if (std::abs(row.norm() - 1) > 1e-3 || std::abs(column.norm() - 1) > 1e-3 || std::abs(row.dot(column)) > 1e-3)
    throw InputError(fmt::format("{}: ImageOrientationPatient {} in {} is not two orthogonal unit vectors", folder,
                                 fmt::join(o, "\\"), file_name(first)));
  Mat3 axes;
  axes.col(0) = row.normalized();
  axes.col(1) = column.normalized();
  axes.col(2) = axes.col(0).cross(axes.col(1)).normalized();
  return axes;
}

// The third spacing from the sorted positions, under the tolerances above; refuses a stack that is
// not one straight, evenly spaced column of slices.
double slice_spacing(const std::vector<SliceHeader>& slices, const Vec3& normal, double min_pixel_spacing,
                     const std::string& folder) {
  const std::size_t n = slices.size();
  if (n == 1) {
    const SliceHeader& s = slices.front();
    for (const auto& candidate : {s.spacing_between_slices, s.slice_thickness})
      if (candidate && *candidate > 0) return *candidate;
    throw InputError(
        fmt::format("{}: a series of one slice ({}) needs a positive SpacingBetweenSlices or "
                    "SliceThickness for its third spacing",
                    folder, file_name(s)));
  }
  for (std::size_t k = 0; k + 1 < n; ++k)
    if (slices[k + 1].along_normal - slices[k].along_normal < kSamePosition)
      throw InputError(fmt::format("{}: two slices at the same position {:.4f} mm along the slice normal ({} and {})",
                                   folder, slices[k].along_normal, file_name(slices[k]), file_name(slices[k + 1])));
  // Slices must lie on the line through the first one along the normal; a gantry-tilted stack
  // shears sideways and is not supported.
  for (const SliceHeader& s : slices) {
    const Vec3 offset = s.position - slices.front().position;
    const double sideways = (offset - offset.dot(normal) * normal).norm();
    if (sideways > kAxisTolerance * min_pixel_spacing)
      throw InputError(
          fmt::format("{}: slice {} lies {:.4g} mm sideways of the stack's axis (the slice normal "
                      "through {}): the slices are not one straight stack, from a mixed series or a "
                      "gantry-tilted acquisition (gantry tilt is not supported)",
                      folder, file_name(s), sideways, file_name(slices.front())));
  }
  std::vector<double> gaps(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) gaps[k] = slices[k + 1].along_normal - slices[k].along_normal;
  const double mean = (slices.back().along_normal - slices.front().along_normal) / static_cast<double>(n - 1);
  std::size_t worst = 0;
  for (std::size_t k = 0; k < gaps.size(); ++k)
    if (std::abs(gaps[k] - mean) > std::abs(gaps[worst] - mean)) worst = k;
  if (std::abs(gaps[worst] - mean) > kGapTolerance * mean) {
    // A missing slice inflates the mean; the median is the gap the scanner meant.
    std::vector<double> sorted = gaps;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double typical = sorted[sorted.size() / 2];
    const double multiple = std::round(gaps[worst] / typical);
    std::string hint;
    if (multiple >= 2 && std::abs(gaps[worst] / typical - multiple) < 0.1)
      hint = fmt::format("; it is about {} times the typical gap of {:.4g} mm: {} slice{} look{} missing", multiple,
                         typical, multiple - 1, multiple > 2 ? "s" : "", multiple > 2 ? "" : "s");
    throw InputError(fmt::format(
        "{}: the slice gap of {:.4g} mm between the slices at {:.4f} and {:.4f} mm along "
        "the slice normal ({} and {}) is {:.1f} % off the mean gap of {:.4g} mm (at most "
        "{:.0f} % is accepted){}",
        folder, gaps[worst], slices[worst].along_normal, slices[worst + 1].along_normal, file_name(slices[worst]),
        file_name(slices[worst + 1]), 100 * std::abs(gaps[worst] - mean) / mean, mean, 100 * kGapTolerance, hint));
  }
  for (std::size_t k = 0; k < n; ++k) {
    const double off = slices[k].along_normal - slices.front().along_normal - static_cast<double>(k) * mean;
    if (std::abs(off) > kGridTolerance * mean)
      throw InputError(
          fmt::format("{}: slice {} lies {:.4g} mm off the evenly spaced grid of mean gap {:.4g} mm "
                      "(at most {:.0f} % of a gap is accepted): the spacing changes along the series",
                      folder, file_name(slices[k]), off, mean, 100 * kGridTolerance));
  }
  return mean;
}

// Stored pixel values of one decoded slice, in row-major order, as integers: the BitsStored low
// bits, sign-extended for PixelRepresentation 1 (the bits above may hold overlays).
template <class Word, class Visit>
void for_each_stored(const std::vector<char>& bytes, const SliceHeader& h, Visit&& visit) {
  const std::size_t count = bytes.size() / sizeof(Word);
  const std::uint64_t mask = (std::uint64_t{1} << h.bits_stored) - 1;  // BitsStored <= 32
  const std::uint64_t sign = std::uint64_t{1} << (h.bits_stored - 1);
  for (std::size_t p = 0; p < count; ++p) {
    Word word;
    std::memcpy(&word, bytes.data() + p * sizeof(Word), sizeof(Word));
    const std::uint64_t raw = static_cast<std::uint64_t>(word) & mask;
    const std::int64_t value = h.pixel_representation == 1 && (raw & sign)
                                   ? static_cast<std::int64_t>(raw) - static_cast<std::int64_t>(mask) - 1
                                   : static_cast<std::int64_t>(raw);
    visit(p, value);
  }
}

template <class Visit>
void visit_stored(const std::vector<char>& bytes, const SliceHeader& h, Visit&& visit) {
  switch (h.bits_allocated) {
    case 8: for_each_stored<std::uint8_t>(bytes, h, visit); break;
    case 16: for_each_stored<std::uint16_t>(bytes, h, visit); break;
    default: for_each_stored<std::uint32_t>(bytes, h, visit); break;
  }
}

// The decoded pixels of one slice (GDCM decompresses whatever transfer syntax it has a codec for).
std::vector<char> decode_slice(const SliceHeader& h, const std::string& folder) {
  const std::string where = fmt::format("{}: file {}", folder, file_name(h));
  gdcm::ImageReader reader;
  reader.SetFileName(h.file.c_str());
  bool read = false;
  try {
    read = reader.Read();
  } catch (const std::exception&) {
    read = false;
  }
  if (!read) throw InputError(fmt::format("{}: the image cannot be read (truncated or corrupt)", where));
  const gdcm::Image& image = reader.GetImage();
  const gdcm::PixelFormat& format = image.GetPixelFormat();
  const std::size_t expected = std::size_t{h.rows} * h.columns * (h.bits_allocated / 8);
  if (image.GetColumns() != h.columns || image.GetRows() != h.rows ||
      (image.GetNumberOfDimensions() > 2 && image.GetDimension(2) > 1) ||
      format.GetBitsAllocated() != h.bits_allocated || format.GetSamplesPerPixel() != 1 ||
      image.GetBufferLength() != expected)
    throw InputError(fmt::format("{}: GDCM reads the image as {} x {} pixels of {} bits, unlike its header", where,
                                 image.GetColumns(), image.GetRows(), format.GetBitsAllocated()));
  const gdcm::DataElement& pixels = image.GetDataElement();
  const gdcm::TransferSyntax& syntax = image.GetTransferSyntax();
  if (pixels.IsEmpty()) throw InputError(fmt::format("{}: the pixel data is missing or truncated", where));
  const std::size_t stored_bytes = pixels.GetByteValue() ? std::size_t{pixels.GetByteValue()->GetLength()} : 0;
  if (!syntax.IsEncapsulated() && stored_bytes < expected)
    throw InputError(
        fmt::format("{}: the pixel data is truncated: {} bytes, expected {}", where, stored_bytes, expected));
  std::vector<char> bytes(expected);
  bool decoded = false;
  try {
    decoded = image.GetBuffer(bytes.data());
  } catch (const std::exception&) {
    decoded = false;
  }
  if (!decoded)
    throw InputError(
        fmt::format("{}: the pixel data in transfer syntax {} cannot be decoded (no codec in GDCM, or "
                    "corrupt data)",
                    where, syntax.GetString() ? syntax.GetString() : "(unknown)"));
  return bytes;
}

// Voxels in the stored type, for a series without rescaling whose type VoxelBuffer holds.
template <class T>
VoxelBuffer stored_voxels(const std::vector<SliceHeader>& slices, const std::string& folder) {
  const std::size_t per_slice = std::size_t{slices.front().rows} * slices.front().columns;
  std::vector<T> voxels(per_slice * slices.size());
  for (std::size_t k = 0; k < slices.size(); ++k) {
    T* out = voxels.data() + k * per_slice;
    visit_stored(decode_slice(slices[k], folder), slices[k],
                 [out](std::size_t p, std::int64_t v) { out[p] = static_cast<T>(v); });
  }
  return voxels;
}

// Voxels rescaled to physical values: int16 when every value is an integer that fits (CT in HU),
// else float32.
VoxelBuffer rescaled_voxels(const std::vector<SliceHeader>& slices, const std::string& folder) {
  const std::size_t per_slice = std::size_t{slices.front().rows} * slices.front().columns;
  std::vector<float> voxels(per_slice * slices.size());
  bool fits_int16 = true;
  for (std::size_t k = 0; k < slices.size(); ++k) {
    const SliceHeader& s = slices[k];
    float* out = voxels.data() + k * per_slice;
    bool finite = true;
    visit_stored(decode_slice(s, folder), s, [&](std::size_t p, std::int64_t stored) {
      const double value = static_cast<double>(stored) * s.slope + s.intercept;
      fits_int16 = fits_int16 && value == std::nearbyint(value) && value >= std::numeric_limits<std::int16_t>::min() &&
                   value <= std::numeric_limits<std::int16_t>::max();
      out[p] = static_cast<float>(value);
      finite = finite && std::isfinite(out[p]);
    });
    if (!finite)
      throw InputError(fmt::format("{}: file {}: RescaleSlope {} and RescaleIntercept {} give values beyond float32",
                                   folder, file_name(s), s.slope, s.intercept));
  }
  if (!fits_int16) return voxels;
  std::vector<std::int16_t> whole(voxels.size());
  std::transform(voxels.begin(), voxels.end(), whole.begin(), [](float v) { return static_cast<std::int16_t>(v); });
  return whole;
}

}  // namespace

Volume read_dicom_series(const std::filesystem::path& folder) {
  const std::string source = folder.string();
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw IoError(fmt::format("{}: no such folder (a DICOM series is read from the folder of its slices)", source));
  std::vector<std::filesystem::path> files;
  try {
    for (const auto& entry : std::filesystem::directory_iterator(folder))
      if (entry.is_regular_file()) files.push_back(entry.path());
  } catch (const std::filesystem::filesystem_error& e) {
    throw IoError(fmt::format("{}: cannot list the folder ({})", source, e.what()));
  }
  // Name order makes the first slice, and so every error message, the same on every run.
  std::sort(files.begin(), files.end());

  const GdcmMessagesOff quiet;
  std::vector<SliceHeader> slices;
  for (const auto& file : files)
    if (auto header = read_slice_header(file, source)) slices.push_back(std::move(*header));
  if (slices.empty())
    throw InputError(fmt::format("{}: no DICOM image files in the folder ({} file{}, none DICOM)", source, files.size(),
                                 files.size() == 1 ? "" : "s"));
  check_one_series(slices, source);
  // From here on the first slice's grid and pixel format stand for every slice's.
  const SliceHeader format = slices.front();
  const std::int64_t voxels = std::int64_t{format.rows} * format.columns * static_cast<std::int64_t>(slices.size());
  if (voxels > kMaxSeriesVoxels)
    throw InputError(fmt::format("{}: {} x {} x {} voxels is over the limit of {} for one series", source,
                                 format.columns, format.rows, slices.size(), kMaxSeriesVoxels));

  VolumeGeometry g;
  g.direction = slice_axes(format, source);
  const Vec3 normal = g.direction.col(2);
  for (SliceHeader& s : slices) s.along_normal = s.position.dot(normal);
  std::stable_sort(slices.begin(), slices.end(),
                   [](const SliceHeader& a, const SliceHeader& b) { return a.along_normal < b.along_normal; });
  // PixelSpacing is [between rows, between columns]: index i (along a row) steps by the second.
  g.size = {format.columns, format.rows, static_cast<std::int64_t>(slices.size())};
  g.spacing = Vec3(format.pixel_spacing[1], format.pixel_spacing[0], 0);
  g.spacing[2] = slice_spacing(slices, normal, std::min(g.spacing[0], g.spacing[1]), source);
  g.origin = slices.front().position;
  g.validate(source);

  const bool rescaled =
      std::any_of(slices.begin(), slices.end(), [](const SliceHeader& s) { return s.slope != 1 || s.intercept != 0; });
  const bool is_signed = format.pixel_representation == 1;
  VoxelBuffer buffer;
  if (rescaled)
    buffer = rescaled_voxels(slices, source);
  else if (format.bits_allocated == 8 && !is_signed)
    buffer = stored_voxels<std::uint8_t>(slices, source);
  else if (format.bits_allocated == 16 && is_signed)
    buffer = stored_voxels<std::int16_t>(slices, source);
  else if (format.bits_allocated == 16)
    buffer = stored_voxels<std::uint16_t>(slices, source);
  else
    buffer = stored_voxels<float>(slices, source);  // int8, int32, uint32
  return Volume(g, std::move(buffer), source);
}

}  // namespace warpslice
