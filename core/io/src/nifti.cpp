#include "warpslice/io/nifti.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>

#include <unistd.h>

#include <fmt/format.h>
#include <nifti2_io.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/memory_budget.hpp"

namespace warpslice {
namespace {

struct NiftiDeleter {
  void operator()(nifti_image* image) const { nifti_image_free(image); }
};

template <class Source>
std::vector<float> scaled(const void* data, std::size_t count, double slope, double intercept) {
  const auto* v = static_cast<const Source*>(data);
  std::vector<float> out(count);
  for (std::size_t k = 0; k < count; ++k) out[k] = static_cast<float>(static_cast<double>(v[k]) * slope + intercept);
  return out;
}

template <class T>
std::vector<T> copied(const void* data, std::size_t count) {
  const auto* v = static_cast<const T*>(data);
  return std::vector<T>(v, v + count);
}

// The NIfTI library prints its complaints on stderr itself. They are caught here (stderr is sent
// to a temporary file for the call; the lock keeps two readers from swapping it at once) and
// folded into the one message the caller gets.
class CapturedStderr {
 public:
  CapturedStderr() : m_lock(mutex()) {
    std::fflush(stderr);
    m_file = std::tmpfile();
    m_saved = m_file ? ::dup(STDERR_FILENO) : -1;
    if (m_saved >= 0) ::dup2(::fileno(m_file), STDERR_FILENO);
  }
  ~CapturedStderr() {
    restore();
    if (m_file) std::fclose(m_file);
  }
  CapturedStderr(const CapturedStderr&) = delete;
  CapturedStderr& operator=(const CapturedStderr&) = delete;

  /// Restores stderr and returns what was printed, its lines joined by "; ".
  std::string text() {
    restore();
    if (!m_file) return {};
    std::rewind(m_file);
    std::string all, line;
    char buffer[512];
    std::size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, m_file)) > 0 && all.size() < 4096) all.append(buffer, n);
    std::string joined;
    std::size_t at = 0;
    while (at < all.size()) {
      auto end = all.find('\n', at);
      if (end == std::string::npos) end = all.size();
      std::string l = all.substr(at, end - at);
      at = end + 1;
      while (!l.empty() && (l.front() == '*' || l.front() == ' ' || l.front() == '-')) l.erase(0, 1);
      if (!l.empty()) joined += (joined.empty() ? "" : "; ") + l;
    }
    return joined;
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  void restore() {
    if (m_saved < 0) return;
    std::fflush(stderr);
    ::dup2(m_saved, STDERR_FILENO);
    ::close(m_saved);
    m_saved = -1;
  }
  std::lock_guard<std::mutex> m_lock;
  std::FILE* m_file = nullptr;
  int m_saved = -1;
};

}  // namespace

Volume read_nifti(const std::filesystem::path& path) {
  const std::string source = path.string();
  if (!std::filesystem::exists(path)) throw IoError(fmt::format("{}: no such file", source));
  std::error_code error;
  if (!std::filesystem::is_regular_file(std::filesystem::status(path, error)))
    throw InputError(fmt::format("{}: not a regular file (a device, pipe or socket); give a file", source));
  require_memory(double(std::filesystem::file_size(path, error)), fmt::format("{}: reading it", source));
  nifti_set_debug_level(0);
  std::unique_ptr<nifti_image, NiftiDeleter> image;
  std::string library_says;
  {
    CapturedStderr captured;
    // Header first: its sizes are checked against the memory budget before the data is read.
    image.reset(nifti_image_read(source.c_str(), 0));
    if (image) {
      require_memory(
          double(image->nvox) * double(image->nbyper) * 2.0,
          fmt::format("{}: {} x {} x {} voxels of {} bytes", source, image->nx, image->ny, image->nz, image->nbyper));
      if (nifti_image_load(image.get()) != 0) image.reset();
    }
    library_says = captured.text();
  }
  if (!image || !image->data)
    throw InputError(
        fmt::format("{}: not a readable NIfTI file ({})", source,
                    library_says.empty() ? "bad header, or data shorter than the header says" : library_says));
  const nifti_image& n = *image;
  if (n.ndim < 2 || n.nt > 1 || n.nu > 1 || n.nv > 1 || n.nw > 1)
    throw InputError(fmt::format("{}: expected a 2-D or 3-D volume, got {} dimensions ({} x {} x {} x {})", source,
                                 n.ndim, n.nx, n.ny, n.nz, n.nt));

  VolumeGeometry g;
  g.size = {n.nx, n.ny, std::max<std::int64_t>(1, n.nz)};
  nifti_dmat44 m{};
  if (n.sform_code > 0) {
    m = n.sto_xyz;
  } else if (n.qform_code > 0) {
    m = n.qto_xyz;
  } else {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m.m[r][c] = r == c ? 1.0 : 0.0;
    m.m[0][0] = n.dx > 0 ? n.dx : 1.0;
    m.m[1][1] = n.dy > 0 ? n.dy : 1.0;
    m.m[2][2] = n.dz > 0 ? n.dz : 1.0;
  }
  // RAS+ (NIfTI) to LPS (ITK, MetaImage): negate world x and y.
  for (int c = 0; c < 4; ++c) m.m[0][c] = -m.m[0][c], m.m[1][c] = -m.m[1][c];
  Mat3 linear;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) linear(r, c) = m.m[r][c];
    g.origin[r] = m.m[r][3];
  }
  if (!linear.allFinite() || !g.origin.allFinite())
    throw InputError(fmt::format("{}: the {} voxel-to-world matrix has a value that is not finite", source,
                                 n.sform_code > 0   ? "sform"
                                 : n.qform_code > 0 ? "qform"
                                                    : "pixdim"));
  for (int a = 0; a < 3; ++a) {
    g.spacing[a] = linear.col(a).norm();
    if (!(g.spacing[a] > 0.0))
      throw InputError(fmt::format("{}: the voxel-to-world matrix has a zero column (axis {})", source, a));
    g.direction.col(a) = linear.col(a) / g.spacing[a];
  }
  g.validate(source);

  const auto count = static_cast<std::size_t>(g.num_voxels());
  if (static_cast<std::size_t>(n.nvox) < count)
    throw InputError(fmt::format("{}: {} voxels stored, expected {}", source, n.nvox, count));
  const bool scaling = n.scl_slope != 0.0 && (n.scl_slope != 1.0 || n.scl_inter != 0.0);
  const double slope = scaling ? n.scl_slope : 1.0;
  const double intercept = scaling ? n.scl_inter : 0.0;
  const void* data = n.data;
  VoxelBuffer voxels;
  switch (n.datatype) {
    case DT_UINT8:
      voxels = scaling ? VoxelBuffer(scaled<std::uint8_t>(data, count, slope, intercept))
                       : VoxelBuffer(copied<std::uint8_t>(data, count));
      break;
    case DT_INT16:
      voxels = scaling ? VoxelBuffer(scaled<std::int16_t>(data, count, slope, intercept))
                       : VoxelBuffer(copied<std::int16_t>(data, count));
      break;
    case DT_UINT16:
      voxels = scaling ? VoxelBuffer(scaled<std::uint16_t>(data, count, slope, intercept))
                       : VoxelBuffer(copied<std::uint16_t>(data, count));
      break;
    case DT_FLOAT32: voxels = scaled<float>(data, count, slope, intercept); break;
    case DT_INT8: voxels = scaled<std::int8_t>(data, count, slope, intercept); break;
    case DT_INT32: voxels = scaled<std::int32_t>(data, count, slope, intercept); break;
    case DT_UINT32: voxels = scaled<std::uint32_t>(data, count, slope, intercept); break;
    case DT_INT64: voxels = scaled<std::int64_t>(data, count, slope, intercept); break;
    case DT_UINT64: voxels = scaled<std::uint64_t>(data, count, slope, intercept); break;
    case DT_FLOAT64: voxels = scaled<double>(data, count, slope, intercept); break;
    default:
      throw InputError(fmt::format("{}: NIfTI datatype {} ({}) is not a scalar type warpslice reads", source,
                                   n.datatype, nifti_datatype_string(n.datatype)));
  }
  if (const auto* floats = std::get_if<std::vector<float>>(&voxels))
    for (std::size_t k = 0; k < floats->size(); ++k)
      if (!std::isfinite((*floats)[k])) throw InputError(fmt::format("{}: voxel {} is not finite", source, k));
  return Volume(g, std::move(voxels), source);
}

}  // namespace warpslice
