#pragma once
// Outputs are written to a temporary file beside the target and renamed into place only once
// complete, so a failed or interrupted write never leaves a half-written file.
#include <filesystem>
#include <string_view>

namespace warpslice {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicFile();

  /// Where to write the content.
  const std::filesystem::path& temporary_path() const { return m_temporary; }
  /// Renames the temporary file onto the target; throws IoError naming the target on failure.
  void commit();

 private:
  std::filesystem::path m_target;
  std::filesystem::path m_temporary;
  bool m_committed = false;
};

/// Writes `bytes` to `path` through an AtomicFile; throws IoError naming the path on failure.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// The whole content of a file; throws IoError naming the path if it cannot be read.
std::string read_file(const std::filesystem::path& path);

/// Lower-case extension including the dot, with ".gz" kept as part of it (".nii.gz").
std::string file_extension(const std::filesystem::path& path);

}  // namespace warpslice
