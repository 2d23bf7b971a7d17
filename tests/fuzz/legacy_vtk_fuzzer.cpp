// libFuzzer target: legacy VTK unstructured grids (.vtk, ASCII and BINARY, versions 4 and 5).
#include "fuzz_input.hpp"
#include "warpslice/io/vtk_unstructured_grid.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  return fuzz::expect_clean_rejection(
      [&] { read_legacy_vtk(fuzz::write_input("input.vtk", fuzz::as_text(data, size))); });
}
