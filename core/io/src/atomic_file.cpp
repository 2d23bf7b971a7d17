#include "warpslice/io/atomic_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/memory_budget.hpp"
#include "warpslice/io/output_set.hpp"

namespace warpslice {

namespace {
std::atomic<unsigned> g_temporary_counter{0};
}

AtomicFile::AtomicFile(std::filesystem::path target) : m_target(std::move(target)) {
  m_temporary = m_target;
  m_temporary += fmt::format(".tmp-{}-{}", ::getpid(), g_temporary_counter++);
}

AtomicFile::~AtomicFile() {
  if (!m_committed) {
    std::error_code ignored;
    std::filesystem::remove(m_temporary, ignored);
  }
}

void AtomicFile::commit() {
  if (OutputSet* set = OutputSet::active()) {
    set->stage(m_temporary, m_target);
    m_committed = true;
    return;
  }
  std::error_code error;
  std::filesystem::rename(m_temporary, m_target, error);
  if (error) throw IoError(fmt::format("{}: cannot write: {}", m_target.string(), error.message()));
  m_committed = true;
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFile file(path);
  {
    std::ofstream out(file.temporary_path(), std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(fmt::format("{}: cannot create the file: {}", path.string(), std::strerror(errno)));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw IoError(fmt::format("{}: write failed: {}", path.string(), std::strerror(errno)));
  }
  file.commit();
}

std::string read_file(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw IoError(fmt::format("{}: cannot open: no such file", path.string()));
  if (std::filesystem::is_directory(status))
    throw IoError(fmt::format("{}: is a directory, expected a file", path.string()));
  // A device or a pipe has no size to check and may never end (/dev/zero).
  if (!std::filesystem::is_regular_file(status))
    throw InputError(fmt::format("{}: not a regular file (a device, pipe or socket); give a file", path.string()));
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error) throw IoError(fmt::format("{}: cannot read its size: {}", path.string(), error.message()));
  require_memory(static_cast<double>(size), fmt::format("{}: reading its {} bytes", path.string(), size));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open: {}", path.string(), std::strerror(errno)));
  std::string content(static_cast<std::size_t>(size), '\0');
  in.read(content.data(), static_cast<std::streamsize>(size));
  if (in.bad() || static_cast<std::uintmax_t>(in.gcount()) != size)
    throw IoError(fmt::format("{}: read failed (the file changed while it was read?)", path.string()));
  if (OutputSet* set = OutputSet::active()) set->note_input(path);
  return content;
}

std::string file_extension(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  const auto ends_with = [&](std::string_view suffix) {
    return name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends_with(".gz")) {
    const std::string stem = name.substr(0, name.size() - 3);
    const auto dot = stem.rfind('.');
    return dot == std::string::npos ? ".gz" : stem.substr(dot) + ".gz";
  }
  const auto dot = name.rfind('.');
  return dot == std::string::npos ? "" : name.substr(dot);
}

}  // namespace warpslice
