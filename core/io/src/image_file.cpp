#include "warpslice/io/image_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <fmt/format.h>
#include <png.h>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/metaimage.hpp"

namespace warpslice {
namespace {

void write_png(const std::filesystem::path& path, const ImagePlane& plane, std::span<const float> intensity,
               const DisplayWindow& window) {
  const auto width = static_cast<int>(plane.size[0]);
  const auto height = static_cast<int>(plane.size[1]);
  const std::vector<std::uint8_t> grey = windowed_grey(intensity, window, path.string());
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_GRAY;
  AtomicFile file(path);
  if (!png_image_write_to_file(&image, file.temporary_path().c_str(), 0, grey.data(), width, nullptr))
    throw IoError(fmt::format("{}: cannot write PNG: {}", path.string(), image.message));
  file.commit();
}

void write_exr(const std::filesystem::path& path, const ImagePlane& plane, std::span<const float> intensity) {
  const auto width = static_cast<int>(plane.size[0]);
  const auto height = static_cast<int>(plane.size[1]);
  AtomicFile file(path);
  try {
    Imf::Header header(width, height);
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    Imf::OutputFile out(file.temporary_path().c_str(), header);
    Imf::FrameBuffer frame;
    frame.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(intensity.data())),
                                 sizeof(float), sizeof(float) * static_cast<std::size_t>(width)));
    out.setFrameBuffer(frame);
    out.writePixels(height);
  } catch (const std::exception& e) {
    throw IoError(fmt::format("{}: cannot write EXR: {}", path.string(), e.what()));
  }
  file.commit();
}

}  // namespace

std::vector<std::uint8_t> windowed_grey(std::span<const float> intensity, const DisplayWindow& window,
                                        const std::string& source) {
  if (!(window.high > window.low))
    throw InputError(fmt::format("{}: display window [{}, {}] is empty", source, window.low, window.high));
  std::vector<std::uint8_t> grey(intensity.size());
  const float scale = 255.0f / (window.high - window.low);
  for (std::size_t k = 0; k < intensity.size(); ++k)
    grey[k] =
        std::isfinite(intensity[k])
            ? static_cast<std::uint8_t>(std::lround(std::clamp((intensity[k] - window.low) * scale, 0.0f, 255.0f)))
            : 0;
  return grey;
}

void write_image_file(const std::filesystem::path& path, const ImagePlane& plane, std::span<const float> intensity,
                      const DisplayWindow& window) {
  if (intensity.size() != static_cast<std::size_t>(plane.num_pixels()))
    throw InputError(fmt::format("{}: {} intensities for a {} x {} image", path.string(), intensity.size(),
                                 plane.size[0], plane.size[1]));
  const std::string ext = file_extension(path);
  if (ext == ".mha" || ext == ".mhd")
    return write_metaimage_plane(path, plane, MetaElementType::Float32, 1, intensity.data());
  if (ext == ".exr") return write_exr(path, plane, intensity);
  if (ext == ".png") return write_png(path, plane, intensity, window);
  throw InputError(fmt::format("{}: unknown image format \"{}\"; use .mha, .mhd, .exr or .png", path.string(), ext));
}

GreyImage read_png(const std::filesystem::path& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    throw InputError(fmt::format("{}: not a readable PNG: {}", path.string(), image.message));
  image.format = PNG_FORMAT_GRAY;
  GreyImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr))
    throw InputError(fmt::format("{}: PNG data is corrupt: {}", path.string(), image.message));
  return out;
}

FloatImage read_exr(const std::filesystem::path& path) {
  try {
    Imf::InputFile in(path.c_str());
    const auto window = in.header().dataWindow();
    FloatImage out;
    out.width = window.max.x - window.min.x + 1;
    out.height = window.max.y - window.min.y + 1;
    out.pixels.resize(static_cast<std::size_t>(out.width) * out.height);
    Imf::FrameBuffer frame;
    char* base = reinterpret_cast<char*>(out.pixels.data()) -
                 (window.min.x + static_cast<std::ptrdiff_t>(window.min.y) * out.width) * sizeof(float);
    frame.insert("Y", Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * static_cast<std::size_t>(out.width)));
    in.setFrameBuffer(frame);
    in.readPixels(window.min.y, window.max.y);
    return out;
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: not a readable EXR: {}", path.string(), e.what()));
  }
}

}  // namespace warpslice
