// libFuzzer target: VTK XML unstructured grids (.vtu: ascii, base64, appended raw and base64, zlib).
#include "fuzz_input.hpp"
#include "warpslice/io/vtk_unstructured_grid.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  return fuzz::expect_clean_rejection([&] { read_vtu(fuzz::write_input("input.vtu", fuzz::as_text(data, size))); });
}
