// libFuzzer target: ultrasound probe JSON (presets, linear, convex, phased).
#include "fuzz_input.hpp"
#include "warpslice/modalities/probe_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  return fuzz::expect_clean_rejection([&] { parse_probe_json(std::string(fuzz::as_text(data, size)), "input.json"); });
}
