#include "warpslice/scene/scene_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/io/atomic_file.hpp"
#include "warpslice/io/image_file.hpp"
#include "warpslice/io/metaimage.hpp"
#include "warpslice/scene/scene_player.hpp"

namespace warpslice {
namespace {

std::vector<float> as_float(std::span<const std::uint8_t> grey) { return {grey.begin(), grey.end()}; }

// PLUS's sequence metafile: the frames as one 3-D MetaImage with each frame's
// ImageToReference transform (pixels to mm: columns u * spacing, v * spacing, the normal, the
// first pixel's centre) and timestamp, which PLUS, 3D Slicer's Sequences and fCal read. As in
// PLUS's own files the element spacing is 1: the transforms carry the pixel size.
class SequenceFile {
 public:
  void add(const UltrasoundFrame& f, double time_s) {
    const ImagePlane& p = f.plane;
    if (m_frames == 0)
      m_plane = p;
    else if (p.size != m_plane.size)
      throw InputError("sequence: frames of different sizes");  // the probe's shape is fixed: cannot happen
    const Vec3 n = p.normal();
    const Vec3 cu = p.u * p.spacing[0], cv = p.v * p.spacing[1];
    m_header += fmt::format(
        "Seq_Frame{0:04d}_ImageToReferenceTransform = {1} {2} {3} {4} {5} {6} {7} {8} {9} {10} {11} {12} 0 0 0 1\n"
        "Seq_Frame{0:04d}_ImageToReferenceTransformStatus = OK\n"
        "Seq_Frame{0:04d}_Timestamp = {13}\nSeq_Frame{0:04d}_ImageStatus = OK\n",
        m_frames, cu.x(), cv.x(), n.x(), p.origin.x(), cu.y(), cv.y(), n.y(), p.origin.y(), cu.z(), cv.z(), n.z(),
        p.origin.z(), time_s);
    m_pixels.insert(m_pixels.end(), f.grey.begin(), f.grey.end());
    ++m_frames;
  }
  void write(const std::filesystem::path& path) const {
    std::string text = fmt::format(
        "ObjectType = Image\nNDims = 3\nAnatomicalOrientation = RAI\nBinaryData = True\nBinaryDataByteOrderMSB = "
        "False\n"
        "CenterOfRotation = 0 0 0\nCompressedData = False\nDimSize = {} {} {}\nElementNumberOfChannels = 1\n"
        "ElementSpacing = 1 1 1\nElementType = MET_UCHAR\nOffset = 0 0 0\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n"
        "UltrasoundImageOrientation = MF\nUltrasoundImageType = BRIGHTNESS\n",
        m_plane.size[0], m_plane.size[1], m_frames);
    text += m_header;
    text += "ElementDataFile = LOCAL\n";
    text.append(reinterpret_cast<const char*>(m_pixels.data()), m_pixels.size());
    write_file_atomically(path, text);
  }

 private:
  ImagePlane m_plane;
  std::int64_t m_frames = 0;
  std::string m_header;
  std::vector<std::uint8_t> m_pixels;
};

// Up to 12 frames, evenly spread, in rows of 4 (each shrunk to at most 320 pixels wide), with a
// 4-pixel grey gutter.
class ContactSheet {
 public:
  explicit ContactSheet(std::size_t frames) {
    const std::size_t n = std::min<std::size_t>(12, frames);
    for (std::size_t k = 0; k < n; ++k) m_wanted.push_back(n == 1 ? 0 : k * (frames - 1) / (n - 1));
  }
  bool wants(std::size_t frame) const { return std::find(m_wanted.begin(), m_wanted.end(), frame) != m_wanted.end(); }
  void add(const UltrasoundFrame& f) {
    const std::int64_t w = f.plane.size[0], h = f.plane.size[1];
    const std::int64_t step = std::max<std::int64_t>(1, (w + 319) / 320);
    Tile t{(w + step - 1) / step, (h + step - 1) / step, {}};
    for (std::int64_t j = 0; j < h; j += step)
      for (std::int64_t i = 0; i < w; i += step) t.pixels.push_back(f.grey[static_cast<std::size_t>(j * w + i)]);
    m_tiles.push_back(std::move(t));
  }
  void write(const std::filesystem::path& path) const {
    if (m_tiles.empty()) return;
    constexpr std::int64_t kGutter = 4, kColumns = 4;
    const std::int64_t tw = m_tiles[0].width, th = m_tiles[0].height;
    const auto count = static_cast<std::int64_t>(m_tiles.size());
    const std::int64_t columns = std::min(kColumns, count), rows = (count + kColumns - 1) / kColumns;
    const std::int64_t width = columns * tw + (columns + 1) * kGutter, height = rows * th + (rows + 1) * kGutter;
    std::vector<float> sheet(static_cast<std::size_t>(width * height), 96.0f);
    for (std::int64_t t = 0; t < count; ++t) {
      const std::int64_t x0 = kGutter + (t % kColumns) * (tw + kGutter), y0 = kGutter + (t / kColumns) * (th + kGutter);
      for (std::int64_t j = 0; j < th; ++j)
        for (std::int64_t i = 0; i < tw; ++i)
          sheet[static_cast<std::size_t>((y0 + j) * width + x0 + i)] =
              m_tiles[static_cast<std::size_t>(t)].pixels[static_cast<std::size_t>(j * tw + i)];
    }
    ImagePlane plane;
    plane.size = {width, height};
    write_image_file(path, plane, sheet, {0.0f, 255.0f});
  }

 private:
  struct Tile {
    std::int64_t width, height;
    std::vector<std::uint8_t> pixels;
  };
  std::vector<std::size_t> m_wanted;
  std::vector<Tile> m_tiles;
};

// Writes one frame's files; if any fails, removes those already written, so that a frame is
// there whole or not at all.
void write_frame(const Scene& scene, const std::filesystem::path& folder, const SceneFrame& frame) {
  const UltrasoundFrame& f = *frame.image;
  const std::string stem = fmt::format("frame_{:04d}", frame.index);
  std::vector<std::filesystem::path> written;
  try {
    if (scene.png) {
      written.push_back(folder / (stem + ".png"));
      write_image_file(written.back(), f.plane, as_float(f.grey), {0.0f, 255.0f});
    }
    if (scene.exr) {
      written.push_back(folder / (stem + ".exr"));
      write_image_file(written.back(), f.plane, f.envelope);
    }
    if (scene.element_ids) {
      written.push_back(folder / (stem + "_ids.mha"));
      write_metaimage_plane(written.back(), f.plane, MetaElementType::Int32, 1, f.element_ids.data());
    }
  } catch (...) {
    std::error_code ignored;
    for (const auto& p : written) std::filesystem::remove(p, ignored);
    throw;
  }
}

}  // namespace

SceneRecording record_scene(const Scene& scene, std::size_t max_frames,
                            std::function<void(const std::string&, double)> progress,
                            std::function<void(const std::string&)> notice) {
  if (!source_kind(scene.source).makes_ultrasound)
    throw InputError(
        fmt::format("{}: an mr source makes no ultrasound; open it with warpslice-probe --scene (its slice "
                    "view), or slice it with warpslice slice",
                    scene.file.string()));
  const auto report = [&](const std::string& label, double fraction) {
    if (progress) progress(label, fraction);
  };
  ScenePlayer player(scene, progress, std::move(notice));
  std::size_t frames = player.num_frames();
  if (max_frames > 0) frames = std::min(frames, max_frames);
  std::error_code error;
  std::filesystem::create_directories(scene.output_folder, error);
  if (error || !std::filesystem::is_directory(scene.output_folder))
    throw IoError(
        fmt::format("{}: cannot create the output folder: {}", scene.output_folder.string(), error.message()));

  SequenceFile sequence;
  ContactSheet sheet(frames);
  SceneRecording r;
  r.frames = frames;
  const std::string label = fmt::format("{} frames of {}", frames, scene.file.string());
  report(label, 0.0);
  for (std::size_t k = 0; k < frames; ++k) {
    const SceneFrame frame = player.render(k);
    write_frame(scene, scene.output_folder, frame);
    if (scene.mha) sequence.add(*frame.image, frame.time_s);
    if (scene.contact_sheet && sheet.wants(k)) sheet.add(*frame.image);
    r.deform_seconds += frame.deform_seconds;
    r.slice_seconds += frame.image->slice_seconds;
    r.acoustic_seconds += frame.image->acoustic_seconds;
    r.display_seconds += frame.image->display_seconds;
    r.most_contact_nodes = std::max(r.most_contact_nodes, frame.contact_nodes);
    report(label, double(k + 1) / double(frames));
  }
  if (scene.mha) sequence.write(scene.output_folder / *scene.mha);
  if (scene.speckle_volume) write_metaimage(scene.output_folder / *scene.speckle_volume, player.speckle(), true);
  if (scene.contact_sheet) sheet.write(scene.output_folder / *scene.contact_sheet);
  return r;
}

}  // namespace warpslice
