#pragma once
// All the files one command writes, committed together: every output goes to a temporary file
// first, and only once all of them are complete are they renamed into place, so a failure on the
// third output leaves the first two untouched (new files absent, existing files as they were).
// Outputs are checked before any work: each must be a file in an existing folder, none may be an
// input of the command or another output, compared by file identity (hard links, "./a" and "a",
// symbolic links), not by name.
//
// While an OutputSet is alive it is the thread's active set: AtomicFile::commit() (and so every
// writer in the library) hands its temporary to the set instead of renaming it, and read_file()
// records what it read as an input. Without one, writers commit file by file as before.
#include <filesystem>
#include <string>
#include <vector>

namespace warpslice {

class OutputSet {
 public:
  OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  /// Removes every temporary not committed, and makes the previously active set active again.
  ~OutputSet();

  /// An input file or folder of the command: no output may be it.
  void add_input(const std::filesystem::path& path);
  /// Reserves an output before the work starts: throws InputError naming it (and `what` it is)
  /// if its folder does not exist, it is a folder or not a regular file, or it is an input or
  /// another output. A MetaImage .mhd claims its .raw data file as well.
  void claim(const std::filesystem::path& target, const std::string& what);
  /// Claims a folder that the command creates or fills (one whose files are claimed as they are
  /// written). Throws if it exists as a file or if its parent folder does not exist.
  void claim_folder(const std::filesystem::path& folder, const std::string& what);

  /// Renames every staged temporary onto its target; on a failure, the targets already replaced
  /// get their old content back and the error names the file that failed. The set is no longer
  /// active afterwards. The set is per thread: a writer on another thread commits on its own.
  void commit();

  /// The thread's active set, or null.
  static OutputSet* active();
  /// Takes over a complete temporary file for `target` (AtomicFile::commit calls this); claims
  /// `target` if it was not claimed.
  void stage(const std::filesystem::path& temporary, const std::filesystem::path& target);
  /// Records a file the command read (read_file calls this).
  void note_input(const std::filesystem::path& path);

  /// How many outputs are staged.
  std::size_t staged() const { return m_staged.size(); }

 private:
  struct Staged {
    std::filesystem::path temporary, target;
  };
  void check_not_an_input(const std::filesystem::path& target, const std::string& what) const;

  std::vector<std::filesystem::path> m_inputs;
  std::vector<std::filesystem::path> m_claimed;  // lexically normal absolute paths
  std::vector<Staged> m_staged;
  std::vector<std::filesystem::path> m_created_folders;
  OutputSet* m_previous = nullptr;
  bool m_committed = false;
};

/// Whether two paths name one file (for existing files, by device and inode; else by their
/// normalized absolute paths with symbolic links in existing parents resolved).
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

}  // namespace warpslice
