// libFuzzer target: deformation setup JSON (materials, fixed, prescribed, forces, probe) against a
// small hexahedral box with two material labels.
#include "fuzz_input.hpp"
#include "warpslice/core/mesh.hpp"
#include "warpslice/meshing/structured_mesh.hpp"
#include "warpslice/models/setup_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace warpslice;
  static const Mesh mesh = [] {
    Mesh m = structured_hex_mesh({2, 2, 2}, Vec3(5, 5, 5), Vec3(0, 0, 0));
    std::vector<std::int32_t> labels(m.num_elements());
    for (std::size_t e = 0; e < labels.size(); ++e) labels[e] = static_cast<std::int32_t>(e % 2);
    m.set_labels(std::move(labels), "fuzz box");
    return m;
  }();
  static const UnstructuredGrid grid = to_unstructured_grid(mesh);
  return fuzz::expect_clean_rejection(
      [&] { parse_setup_json(std::string(fuzz::as_text(data, size)), "setup.json", mesh, grid); });
}
