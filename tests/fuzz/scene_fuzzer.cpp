// libFuzzer target: scene JSON (warpslice run).
#include "fuzz_input.hpp"
#include "warpslice/scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  return fuzz::expect_clean_rejection(
      [&] { parse_scene_json(std::string(fuzz::as_text(data, size)), fuzz::scratch_file("scene.json")); });
}
