// Every input the fuzzers found a fault with (tests/fuzz/regressions/, named
// <reader>_<fault>_<hash>.<ext>) must now be refused cleanly: InputError or IoError, nothing else.
#include <gtest/gtest.h>

#include "warpslice/core/error.hpp"
#include "warpslice/io/mesh_file.hpp"
#include "warpslice/io/plane_file.hpp"
#include "warpslice/io/volume_file.hpp"
#include "warpslice/meshing/surface_file.hpp"

namespace warpslice {
namespace {

TEST(FuzzRegressions, EveryFoundInputIsRefusedCleanly) {
  int inputs = 0;
  for (const auto& entry : std::filesystem::directory_iterator(WARPSLICE_FUZZ_REGRESSIONS)) {
    const std::filesystem::path path = entry.path();
    const std::string reader = path.filename().string().substr(0, path.filename().string().find('_'));
    SCOPED_TRACE(path.string());
    try {
      if (reader == "surface")
        read_surface_file(path, IsolationLimits{5.0, 0.0});
      else if (reader == "volume")
        read_volume(path);
      else if (reader == "mesh")
        read_mesh_file(path);
      else if (reader == "plane")
        read_plane_file(path);
      else
        ADD_FAILURE() << "unknown reader prefix " << reader;
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      // The checks before OpenMesh must catch what a PLY or STL header gets wrong themselves: the
      // child process is the last resort for faults in the body (OBJ lines, OFF faces), which
      // are not read before OpenMesh.
      const std::string message = e.what();
      if (path.extension() == ".ply" || path.extension() == ".stl") {
        for (const char* last_resort : {"crashed", "did not finish", "ran out of memory", "without an answer"})
          EXPECT_EQ(message.find(last_resort), std::string::npos) << message;
      }
    } catch (const IoError&) {
    }
    ++inputs;
  }
  EXPECT_GE(inputs, 8);
}

}  // namespace
}  // namespace warpslice
