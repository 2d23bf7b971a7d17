#include "screenshot.hpp"

#include <cstdio>
#include <vector>

#include <GL/gl.h>
#include <png.h>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"

namespace warpslice::probe_demo {

void write_screenshot(const std::filesystem::path& path, int width, int height) {
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * height * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, pixels.data());
  AtomicFile file(path);
  FILE* out = std::fopen(file.temporary_path().c_str(), "wb");
  if (!out) throw IoError(fmt::format("{}: cannot write the screenshot", path.string()));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(out);
    throw IoError(fmt::format("{}: libpng failed writing the screenshot", path.string()));
  }
  png_init_io(png, out);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  // OpenGL's rows run bottom-up; a PNG's top-down.
  for (int y = height - 1; y >= 0; --y) png_write_row(png, pixels.data() + static_cast<std::size_t>(y) * width * 3);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(out) != 0) throw IoError(fmt::format("{}: cannot write the screenshot", path.string()));
  file.commit();
}

}  // namespace warpslice::probe_demo
