// libFuzzer target: MetaImage (.mha, header and LOCAL data, raw and zlib).
#include "fuzz_input.hpp"
#include "warpslice/io/metaimage.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  return fuzz::expect_clean_rejection(
      [&] { read_metaimage(fuzz::write_input("input.mha", fuzz::as_text(data, size))); });
}
