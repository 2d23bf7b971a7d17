#pragma once
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

namespace warpslice::testing {

/// A fresh, empty folder for one test's files (under WARPSLICE_TEST_TMP when ctest sets it),
/// named after the running test, if any.
inline std::filesystem::path scratch_dir(const std::string& name) {
  const char* root = std::getenv("WARPSLICE_TEST_TMP");
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test = info ? std::string("_") + info->test_suite_name() + "_" + info->name() : "";
  std::filesystem::path dir =
      std::filesystem::path(root ? root : std::filesystem::temp_directory_path().string()) / (name + test);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Expects `f` to throw a std::exception whose message contains every one of `parts`.
inline void expect_error_mentions(const std::function<void()>& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "expected an error mentioning " << *parts.begin();
  } catch (const std::exception& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << "message: " << e.what();
  }
}

}  // namespace warpslice::testing
