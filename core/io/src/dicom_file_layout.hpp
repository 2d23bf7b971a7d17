#pragma once
// Byte-level checks of a DICOM file before GDCM parses it. GDCM (as Debian builds it, asserts on)
// aborts the process on a file meta group cut short, and reads native pixel data cut short as if
// it were whole; these checks turn both into error messages.
#include <cstdint>
#include <filesystem>
#include <string>

namespace warpslice::io_detail {

enum class DicomFileStart {
  NotDicom,    // neither of the two below: a README, an index, an image of another format
  Part10,      // 128-byte preamble and "DICM", then the file meta group
  RawDataSet,  // no preamble, starts with a group 0002 or 0008 element (old ACR-NEMA style)
};

DicomFileStart dicom_file_start(const std::filesystem::path& file);

/// For a Part 10 file: empty when the file meta group is whole and well formed and a data set
/// follows it, else what is wrong.
std::string file_meta_problem(const std::filesystem::path& file);

/// For the Pixel Data element whose value starts at `value_offset` (where GDCM stops reading up
/// to Pixel Data, skipping it): empty when it is encapsulated, or native and holding
/// `expected_bytes` within the file; else what is wrong. The element header is read in the data
/// set's encoding.
std::string pixel_data_problem(const std::filesystem::path& file, std::uint64_t value_offset, bool explicit_vr,
                               bool big_endian, std::uint64_t expected_bytes);

}  // namespace warpslice::io_detail
