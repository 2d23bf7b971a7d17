// libFuzzer target: closed surfaces through OpenMesh (.stl ASCII and binary, .obj, .off, .ply).
// The first byte picks the format; the rest is the file.
#include "fuzz_input.hpp"
#include "warpslice/meshing/surface_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  if (size == 0) return 0;
  static const char* const kExtensions[] = {".stl", ".obj", ".off", ".ply"};
  const std::string name = std::string("input") + kExtensions[data[0] % 4];
  const auto path = fuzz::write_input(name, fuzz::as_text(data + 1, size - 1));
  // A reader hang is bounded at 2 s here (60 s by default), below libFuzzer's -timeout of 10 s.
  return fuzz::expect_clean_rejection([&] { read_surface_file(path, IsolationLimits{2.0, 0.0}); });
}
