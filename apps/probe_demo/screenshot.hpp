#pragma once
// The window's framebuffer as an RGB PNG (written to a temporary file, then renamed).
#include <filesystem>

namespace warpslice::probe_demo {

void write_screenshot(const std::filesystem::path& path, int width, int height);

}  // namespace warpslice::probe_demo
