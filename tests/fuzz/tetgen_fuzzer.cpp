// libFuzzer target: TetGen .node/.ele pairs. The input is the .node text, a line "@@", then the
// .ele text (without the marker, all of it is the .node and the .ele is empty).
#include "fuzz_input.hpp"
#include "warpslice/io/tetgen_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  const std::string_view input = fuzz::as_text(data, size);
  const auto marker = input.find("\n@@\n");
  fuzz::write_input("input.node", input.substr(0, marker));
  fuzz::write_input("input.ele", marker == std::string_view::npos ? std::string_view() : input.substr(marker + 4));
  return fuzz::expect_clean_rejection([&] { read_tetgen_files(fuzz::scratch_file("input.node")); });
}
