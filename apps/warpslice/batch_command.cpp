// warpslice batch: a sweep of scenes on Dask distributed. The engine is the Python package's
// warpslice.batch (Dask is Python); this command finds the package and hands over to Debian's
// python3 running it, with the same arguments.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "warpslice/core/error.hpp"

namespace warpslice::cli {
namespace {

// Where warpslice/__init__.py is: $WARPSLICE_PYTHONPATH, the installed package beside this
// program (<prefix>/bin -> <prefix>/<python dir>), or the build tree's.
std::filesystem::path package_root() {
  const auto has_package = [](const std::filesystem::path& root) {
    std::error_code ec;
    return !root.empty() && std::filesystem::exists(root / "warpslice" / "__init__.py", ec);
  };
  if (const char* env = std::getenv("WARPSLICE_PYTHONPATH"); env && *env) return env;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = self.parent_path().parent_path() / WARPSLICE_PYTHON_INSTALL_DIR;
    if (has_package(installed)) return installed;
  }
  if (has_package(WARPSLICE_PYTHON_BUILD_DIR)) return WARPSLICE_PYTHON_BUILD_DIR;
  throw InputError(
      "batch: the warpslice Python package is not there (build with -DWARPSLICE_BUILD_PYTHON=ON and "
      "python3-dev, pybind11-dev installed, or set WARPSLICE_PYTHONPATH)");
}

}  // namespace

int run_batch(const BatchArgs& args) {
  const std::filesystem::path root = package_root();
  std::string path = root.string();
  if (const char* old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
  ::setenv("PYTHONPATH", path.c_str(), 1);
  std::vector<std::string> words{WARPSLICE_PYTHON_EXECUTABLE, "-m", "warpslice.batch", args.sweep.string()};
  if (!args.scheduler.empty()) words.insert(words.end(), {"--scheduler", args.scheduler});
  if (!args.out.empty()) words.insert(words.end(), {"--out", args.out.string()});
  words.insert(words.end(), {"--workers", std::to_string(args.workers)});
  if (args.serial) words.emplace_back("--serial");
  if (args.quiet) words.emplace_back("--quiet");
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  ::execv(WARPSLICE_PYTHON_EXECUTABLE, argv.data());
  throw InputError(fmt::format("batch: cannot run {}: {}", WARPSLICE_PYTHON_EXECUTABLE, std::strerror(errno)));
}

}  // namespace warpslice::cli
