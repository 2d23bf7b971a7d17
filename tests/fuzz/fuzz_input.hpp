#pragma once
// What every reader fuzzer shares: the input as a file with the reader's extension (the readers
// take paths, and reading the file is part of what is fuzzed), a small memory budget so that a
// size the input announces is refused rather than allocated, and the rule that only
// warpslice::InputError and IoError may leave a reader: anything else escapes and libFuzzer
// reports it, as it reports crashes, leaks, hangs and sanitizer findings.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "warpslice/core/error.hpp"
#include "warpslice/core/memory_budget.hpp"

namespace warpslice::fuzz {

inline std::filesystem::path scratch_file(const std::string& name) {
  static const std::filesystem::path folder = [] {
    auto f = std::filesystem::temp_directory_path() / ("warpslice_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(f);
    set_memory_budget(std::uint64_t{256} << 20);
    return f;
  }();
  return folder / name;
}

inline std::filesystem::path write_input(const std::string& name, std::string_view bytes) {
  const auto path = scratch_file(name);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

/// Runs `read`; bad input may only end as InputError or IoError.
template <class Read>
int expect_clean_rejection(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  } catch (const IoError&) {
  }
  return 0;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace warpslice::fuzz
