// OutputSet: a command's outputs are committed together or not at all.
#include <fstream>

#include <gtest/gtest.h>

#include "io_test_support.hpp"
#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/output_set.hpp"

namespace warpslice {
namespace {

std::vector<std::string> names_in(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(OutputSet, CommitsEveryStagedFileTogether) {
  const auto dir = testing::scratch_dir("output_set");
  write_file_atomically(dir / "a.txt", "old a");
  {
    OutputSet outputs;
    outputs.claim(dir / "a.txt", "first");
    outputs.claim(dir / "b.txt", "second");
    write_file_atomically(dir / "a.txt", "new a");
    write_file_atomically(dir / "b.txt", "new b");
    EXPECT_EQ(outputs.staged(), 2u);
    EXPECT_EQ(read_file(dir / "a.txt"), "old a") << "nothing is placed before commit()";
    EXPECT_FALSE(std::filesystem::exists(dir / "b.txt"));
    outputs.commit();
    EXPECT_EQ(OutputSet::active(), nullptr);
  }
  EXPECT_EQ(read_file(dir / "a.txt"), "new a");
  EXPECT_EQ(read_file(dir / "b.txt"), "new b");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"a.txt", "b.txt"})) << "no temporary or backup is left";
}

TEST(OutputSet, AFailedRenameRestoresTheFilesAlreadyPlaced) {
  const auto dir = testing::scratch_dir("output_set");
  write_file_atomically(dir / "a.txt", "old a");
  {
    OutputSet outputs;
    outputs.claim(dir / "a.txt", "first");
    outputs.claim(dir / "b.txt", "second");
    write_file_atomically(dir / "a.txt", "new a");
    write_file_atomically(dir / "b.txt", "new b");
    // The second target becomes a folder with a file in it: renaming onto it must fail.
    std::filesystem::create_directory(dir / "b.txt");
    std::ofstream(dir / "b.txt" / "keep") << "x";  // not through the set, which would stage it
    EXPECT_THROW(outputs.commit(), IoError);
  }
  EXPECT_EQ(read_file(dir / "a.txt"), "old a") << "the first output got its old content back";
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"a.txt", "b.txt"})) << "no temporary or backup is left";
  EXPECT_EQ(read_file(dir / "b.txt" / "keep"), "x");
}

TEST(OutputSet, WithoutCommitNothingAppears) {
  const auto dir = testing::scratch_dir("output_set");
  write_file_atomically(dir / "a.txt", "old a");
  {
    OutputSet outputs;
    write_file_atomically(dir / "a.txt", "new a");  // claimed as it is staged
    write_file_atomically(dir / "c.txt", "new c");
  }
  EXPECT_EQ(read_file(dir / "a.txt"), "old a");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"a.txt"}));
}

TEST(OutputSet, RefusesInputsAndDuplicatesByIdentity) {
  const auto dir = testing::scratch_dir("output_set");
  write_file_atomically(dir / "in.mha", "volume");
  std::filesystem::create_hard_link(dir / "in.mha", dir / "hard.mha");
  std::filesystem::create_directory(dir / "sub");
  OutputSet outputs;
  outputs.add_input(dir / "in.mha");
  testing::expect_error_mentions([&] { outputs.claim(dir / "hard.mha", "image"); }, {"overwrite the input"});
  testing::expect_error_mentions([&] { outputs.claim(dir / "sub" / ".." / "in.mha", "image"); },
                                 {"overwrite the input"});
  outputs.claim(dir / "out.mhd", "image");
  testing::expect_error_mentions([&] { outputs.claim(dir / "out.raw", "ids"); }, {"two outputs"});
  testing::expect_error_mentions([&] { outputs.claim(dir / "sub", "ids"); }, {"folder"});
  testing::expect_error_mentions([&] { outputs.claim(dir / "missing" / "x.mha", "ids"); }, {"does not exist"});
  // What the command read counts as an input when it is staged.
  EXPECT_EQ(read_file(dir / "in.mha"), "volume");
  EXPECT_THROW(write_file_atomically(dir / "in.mha", "overwritten"), InputError);
  EXPECT_EQ(read_file(dir / "in.mha"), "volume");
}

}  // namespace
}  // namespace warpslice
