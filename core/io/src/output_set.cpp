#include "warpslice/io/output_set.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"

namespace warpslice {
namespace {

thread_local OutputSet* t_active = nullptr;

std::filesystem::path normal_absolute(const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::path absolute = std::filesystem::weakly_canonical(std::filesystem::absolute(path, error), error);
  if (error) absolute = std::filesystem::absolute(path, error).lexically_normal();
  return absolute;
}

bool exists_no_follow(const std::filesystem::path& path) {
  std::error_code error;
  return std::filesystem::exists(std::filesystem::symlink_status(path, error));
}

}  // namespace

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code error;
  if (std::filesystem::exists(a, error) && std::filesystem::exists(b, error)) {
    const bool same = std::filesystem::equivalent(a, b, error);
    if (!error) return same;
  }
  return normal_absolute(a) == normal_absolute(b);
}

OutputSet::OutputSet() : m_previous(t_active) { t_active = this; }

OutputSet::~OutputSet() {
  if (t_active == this) t_active = m_previous;
  if (m_committed) return;
  std::error_code ignored;
  for (const Staged& s : m_staged) std::filesystem::remove(s.temporary, ignored);
  // Only folders this set made, and only if nothing else was put in them.
  for (auto f = m_created_folders.rbegin(); f != m_created_folders.rend(); ++f) std::filesystem::remove(*f, ignored);
}

OutputSet* OutputSet::active() { return t_active; }

void OutputSet::add_input(const std::filesystem::path& path) { m_inputs.push_back(path); }

void OutputSet::note_input(const std::filesystem::path& path) {
  for (const auto& known : m_inputs)
    if (known == path) return;
  m_inputs.push_back(path);
}

void OutputSet::check_not_an_input(const std::filesystem::path& target, const std::string& what) const {
  for (const auto& input : m_inputs)
    if (same_file(target, input))
      throw InputError(fmt::format("{}: the {} would overwrite the input {}; write it elsewhere", target.string(), what,
                                   input.string()));
}

void OutputSet::claim(const std::filesystem::path& target, const std::string& what) {
  const std::string name = target.string();
  if (target.empty() || target.filename().empty() || target.filename() == "." || target.filename() == "..")
    throw InputError(fmt::format("\"{}\": the {} needs a file name", name, what));
  std::error_code error;
  const auto parent = target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
  if (!std::filesystem::is_directory(parent, error))
    throw InputError(fmt::format("{}: the {}'s folder {} does not exist", name, what, parent.string()));
  if (::access(parent.c_str(), W_OK) != 0)
    throw InputError(fmt::format("{}: the {}'s folder {} is not writable", name, what, parent.string()));
  const auto status = std::filesystem::status(target, error);
  if (std::filesystem::is_directory(status))
    throw InputError(fmt::format("{}: the {} is an existing folder, not a file", name, what));
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw InputError(fmt::format("{}: the {} exists and is not a regular file (a device, pipe or socket)", name, what));
  check_not_an_input(target, what);
  const auto absolute = normal_absolute(target);
  for (const auto& other : m_claimed)
    if (other == absolute || same_file(other, target))
      throw InputError(fmt::format("{}: given as two outputs of one command (the {} and another)", name, what));
  m_claimed.push_back(absolute);
  if (file_extension(target) == ".mhd")  // the data file write_metaimage puts beside it, raw or zlib
    for (const char* data : {".raw", ".zraw"}) {
      std::filesystem::path raw = target;
      raw.replace_extension(data);
      claim(raw, what + "'s data file");
    }
}

void OutputSet::claim_folder(const std::filesystem::path& folder, const std::string& what) {
  std::error_code error;
  const auto status = std::filesystem::status(folder, error);
  if (std::filesystem::exists(status)) {
    if (!std::filesystem::is_directory(status))
      throw InputError(fmt::format("{}: the {} exists and is not a folder", folder.string(), what));
    check_not_an_input(folder, what);
    return;
  }
  const auto parent = folder.parent_path().empty() ? std::filesystem::path(".") : folder.parent_path();
  if (!std::filesystem::is_directory(parent, error))
    throw InputError(
        fmt::format("{}: the {}'s parent folder {} does not exist", folder.string(), what, parent.string()));
  if (!std::filesystem::create_directory(folder, error) || error)
    throw IoError(fmt::format("{}: cannot create the {}: {}", folder.string(), what, error.message()));
  m_created_folders.push_back(folder);
}

void OutputSet::stage(const std::filesystem::path& temporary, const std::filesystem::path& target) {
  const auto absolute = normal_absolute(target);
  bool claimed = false;
  for (const auto& c : m_claimed) claimed = claimed || c == absolute;
  if (!claimed) claim(target, "output");
  // Inputs the command read after the claim (a .mhd's data file, say) are checked again here.
  check_not_an_input(target, "output");
  m_staged.push_back({temporary, target});
}

void OutputSet::commit() {
  // Existing targets are moved aside first, so that a failed rename can put every one back.
  struct Replaced {
    std::filesystem::path target, backup;
  };
  std::vector<Replaced> replaced;
  std::vector<std::filesystem::path> placed;
  std::error_code error;
  const auto roll_back = [&] {
    std::error_code ignored;
    for (const auto& p : placed) std::filesystem::remove(p, ignored);
    for (auto r = replaced.rbegin(); r != replaced.rend(); ++r) std::filesystem::rename(r->backup, r->target, ignored);
  };
  for (std::size_t k = 0; k < m_staged.size(); ++k) {
    const Staged& s = m_staged[k];
    std::error_code status_error;
    if (std::filesystem::is_directory(std::filesystem::symlink_status(s.target, status_error))) {
      roll_back();
      throw IoError(
          fmt::format("{}: cannot write: a folder has appeared there since the command started", s.target.string()));
    }
    if (exists_no_follow(s.target)) {
      std::filesystem::path backup = s.temporary;
      backup += ".previous";
      std::filesystem::rename(s.target, backup, error);
      if (error) {
        roll_back();
        throw IoError(fmt::format("{}: cannot replace the file: {}", s.target.string(), error.message()));
      }
      replaced.push_back({s.target, backup});
    }
    std::filesystem::rename(s.temporary, s.target, error);
    if (error) {
      roll_back();
      throw IoError(fmt::format("{}: cannot write: {}", s.target.string(), error.message()));
    }
    placed.push_back(s.target);
  }
  m_committed = true;
  // Done: later writes (none are expected) commit file by file again instead of being staged.
  if (t_active == this) t_active = m_previous;
  for (const auto& r : replaced) std::filesystem::remove(r.backup, error);
}

}  // namespace warpslice
