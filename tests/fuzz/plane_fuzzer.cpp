// libFuzzer target: image plane JSON.
#include "fuzz_input.hpp"
#include "warpslice/io/plane_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  return fuzz::expect_clean_rejection([&] { parse_plane_json(std::string(fuzz::as_text(data, size)), "input.json"); });
}
