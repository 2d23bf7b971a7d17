// libFuzzer target: NIfTI-1/2 (.nii) through the NIfTI library.
#include "fuzz_input.hpp"
#include "warpslice/io/nifti.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  return fuzz::expect_clean_rejection([&] { read_nifti(fuzz::write_input("input.nii", fuzz::as_text(data, size))); });
}
