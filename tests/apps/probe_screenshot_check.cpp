// Checks a warpslice-probe screenshot against the headless frame of the same pose: the window
// is not blank, its image panel holds exactly the headless frame's pixels (at the panel's whole
// zoom), and its counters say every scripted frame was rendered and shown.
//   probe_screenshot_check WINDOW.png WINDOW.json HEADLESS_FRAME.png FRAMES
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <png.h>
#include <nlohmann/json.hpp>

#include "warpslice/io/image_file.hpp"

namespace {

struct Rgb {
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;  // 3 bytes a pixel, top row first
};

bool read_rgb(const char* path, Rgb& image) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path)) return false;
  png.format = PNG_FORMAT_RGB;
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  image.pixels.resize(PNG_IMAGE_SIZE(png));
  return png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr) != 0;
}

int fail(const std::string& why) {
  std::fprintf(stderr, "probe_screenshot_check: FAIL: %s\n", why.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) return fail("usage: probe_screenshot_check WINDOW.png WINDOW.json HEADLESS_FRAME.png FRAMES");
  Rgb window;
  if (!read_rgb(argv[1], window)) return fail(std::string("cannot read ") + argv[1]);
  std::ifstream report_file(argv[2]);
  std::stringstream text;
  text << report_file.rdbuf();
  const nlohmann::json report = nlohmann::json::parse(text.str(), nullptr, false);
  if (report.is_discarded()) return fail(std::string("cannot parse ") + argv[2]);
  const warpslice::GreyImage frame = warpslice::read_png(argv[3]);
  const int frames = std::stoi(argv[4]);

  // Not blank: many colours across the window, and the 3-D view (right of the image) drawn.
  std::set<int> colours;
  for (std::size_t p = 0; p + 2 < window.pixels.size(); p += 3)
    colours.insert(window.pixels[p] << 16 | window.pixels[p + 1] << 8 | window.pixels[p + 2]);
  if (colours.size() < 64) return fail("the window is nearly blank: " + std::to_string(colours.size()) + " colours");
  std::set<int> view_colours;
  for (int y = window.height / 4; y < window.height / 2; ++y)
    for (int x = window.width * 3 / 5; x < window.width * 4 / 5; ++x) {
      const auto* q = &window.pixels[3 * (static_cast<std::size_t>(y) * window.width + x)];
      view_colours.insert(q[0] << 16 | q[1] << 8 | q[2]);
    }
  if (view_colours.size() < 4) return fail("the 3-D view is empty");

  // The counters.
  if (report.at("scripted_frames").get<int>() != frames)
    return fail("the window rendered " + report.at("scripted_frames").dump() + " scripted frames, not " + argv[4]);
  if (report.at("images_shown").get<int>() < frames || report.at("last_sequence").get<int>() < frames)
    return fail("the image counter did not advance to every frame: " + report.dump());
  if (report.at("frames_drawn").get<int>() <= frames)
    return fail("the frame counter did not advance: " + report.dump());

  // The image panel: every pixel of the headless frame, at the panel's whole zoom.
  const auto& image = report.at("image");
  const int x0 = static_cast<int>(image.at("x").get<double>()), y0 = static_cast<int>(image.at("y").get<double>());
  const int scale = image.at("scale").get<int>();
  if (scale < 1) return fail("the image panel shows the image shrunk; enlarge the window for this check");
  if (image.at("width").get<int>() != frame.width || image.at("height").get<int>() != frame.height)
    return fail("the panel's image is " + image.at("width").dump() + " x " + image.at("height").dump() +
                ", the headless frame " + std::to_string(frame.width) + " x " + std::to_string(frame.height));
  if (x0 + scale * frame.width > window.width || y0 + scale * frame.height > window.height)
    return fail("the image panel lies outside the window");
  long differing = 0;
  for (int j = 0; j < frame.height; ++j)
    for (int i = 0; i < frame.width; ++i) {
      const int x = x0 + scale * i + scale / 2, y = y0 + scale * j + scale / 2;
      const auto* q = &window.pixels[3 * (static_cast<std::size_t>(y) * window.width + x)];
      const unsigned char g = frame.pixels[static_cast<std::size_t>(j) * frame.width + i];
      if (q[0] != g || q[1] != g || q[2] != g) ++differing;
    }
  if (differing > 0)
    return fail(std::to_string(differing) + " of " + std::to_string(frame.width * frame.height) +
                " image pixels differ from the headless frame");
  std::printf(
      "probe_screenshot_check: ok: %zu colours, the %d x %d image at zoom %d equals the headless frame, %d "
      "frames rendered, %d interface frames\n",
      colours.size(), frame.width, frame.height, scale, frames, report.at("frames_drawn").get<int>());
  return 0;
}
