// libFuzzer target: Gmsh meshes (.msh: MSH 4.1 ASCII and binary, MSH 2.2 ASCII).
#include "fuzz_input.hpp"
#include "warpslice/io/gmsh_mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  return fuzz::expect_clean_rejection([&] { read_gmsh(fuzz::write_input("input.msh", fuzz::as_text(data, size))); });
}
