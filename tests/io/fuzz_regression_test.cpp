// Every input the fuzzers found a fault with (tests/fuzz/regressions/, named
// <reader>_<fault>_<hash>.<ext>) must now be refused cleanly: InputError or IoError, nothing else.
#include <gtest/gtest.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/io/mesh_file.hpp"
#include "warpslice/core/io/plane_file.hpp"
#include "warpslice/core/io/surface_file.hpp"
#include "warpslice/core/io/volume_file.hpp"

namespace warpslice {
namespace {

TEST(FuzzRegressions, EveryFoundInputIsRefusedCleanly) {
  int inputs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(WARPSLICE_FUZZ_REGRESSIONS)) {
    const std::filesystem::path path = entry.path();
    const std::string reader = path.filename().string().substr(0, path.filename().string().find('_'));
    SCOPED_TRACE(path.string());
    try {
      if (reader == "surface") read_surface_file(path, IsolationLimits{5.0, 0.0});
      else if (reader == "volume") read_volume(path);
      else if (reader == "mesh") read_mesh_file(path);
      else if (reader == "plane") read_plane_file(path);
      else ADD_FAILURE() << "unknown reader prefix " << reader;
      ADD_FAILURE() << "accepted";
    } catch (const InputError&) {
    } catch (const IoError&) {
    }
    ++inputs;
  }
  EXPECT_GE(inputs, 8);
}

}  // namespace
}  // namespace warpslice
