#include "warpslice/io/volume_file.hpp"

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/dicom_series.hpp"
#include "warpslice/io/metaimage.hpp"
#include "warpslice/io/nifti.hpp"

namespace warpslice {

Volume read_volume(const std::filesystem::path& path) {
  std::error_code not_a_folder;
  if (std::filesystem::is_directory(path, not_a_folder)) return read_dicom_series(path);
  const std::string ext = file_extension(path);
  if (ext == ".mha" || ext == ".mhd") return read_metaimage(path);
  if (ext == ".nii" || ext == ".nii.gz" || ext == ".hdr" || ext == ".hdr.gz") return read_nifti(path);
  throw InputError(
      fmt::format("{}: unknown volume format \"{}\"; use .mha, .mhd, .nii or .nii.gz, or "
                  "the folder of a DICOM series",
                  path.string(), ext));
}

}  // namespace warpslice
