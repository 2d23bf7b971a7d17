#include "live_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/io/image_file.hpp"

namespace warpslice::probe_demo {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void apply_view_options(const ViewOptions& options, LiveSettings& settings) {
  if (options.probe_preset) {
    Probe p = probe_preset(*options.probe_preset);
    p.pose = settings.probe.pose;
    settings.probe = p;
    settings.ultrasound.beam.aperture_mm = p.elevation_mm;
    settings.ultrasound.beam.focal_width_mm = std::min(settings.ultrasound.beam.focal_width_mm, p.elevation_mm);
    ++settings.probe_version;
  }
  if (options.modality) settings.modality = *options.modality;
  if (options.window_preset) settings.window = ct_window_preset(*options.window_preset);
  if (options.overlays) settings.overlays = *options.overlays;
}

LiveRenderer::LiveRenderer(const Scene& scene, std::function<void(const std::string&, double)> progress,
                           std::function<void(const std::string&)> notice)
    : m_player(std::make_unique<ScenePlayer>(
          [&] {
            Scene live = scene;
            live.reach = ProbeReach::Mesh;  // a live probe may go anywhere on the body
            return live;
          }(),
          std::move(progress), std::move(notice))),
      m_model(scene.model) {}

LiveRenderer::~LiveRenderer() = default;

LiveSettings LiveRenderer::initial_settings() const {
  const Scene& scene = m_player->scene();
  LiveSettings s;
  s.probe = scene.probe;
  s.ultrasound = scene.ultrasound;
  s.model = scene.model;
  if (!source_kind(scene.source).makes_ultrasound) s.modality = Modality::VolumeSlice;
  s.window = default_window(scene.source, m_player->volume());
  return s;
}

ProbePose LiveRenderer::start_pose() const {
  const Scene& scene = m_player->scene();
  return scene.trajectory.at(scene.trajectory.start_time());
}

std::string LiveRenderer::volume_name() const { return source_kind(m_player->scene().source).volume_name; }

std::string LiveRenderer::apply(const LiveSettings& settings) {
  std::string warning;
  if (m_probe_version != settings.probe_version) {
    m_probe_version = settings.probe_version;  // tried once, whatever comes of it
    try {
      m_player->set_probe(settings.probe, settings.ultrasound);
      m_display_version = settings.display_version;  // the new simulator has the settings' chain
    } catch (const std::exception& e) {
      warning = e.what();
    }
  }
  if (m_display_version != settings.display_version) {
    m_player->set_display(settings.ultrasound.display);
    m_display_version = settings.display_version;
  }
  if (m_model != settings.model && m_tried_model != settings.model) {
    m_tried_model = settings.model;
    try {
      m_player->set_model(settings.model);
      m_model = settings.model;
    } catch (const std::exception& e) {
      warning += (warning.empty() ? "" : "; ") + std::string(e.what());
    }
  }
  return warning;
}

LiveFrame LiveRenderer::render(const ProbePose& pose, const LiveSettings& settings, std::uint64_t sequence,
                               double time_s) {
  LiveFrame out;
  out.warning = apply(settings);
  out.sequence = sequence;
  out.time_s = time_s;
  out.pose = pose;
  out.modality = settings.modality;
  out.model = m_model;
  std::span<const std::int32_t> ids;
  if (settings.modality == Modality::Ultrasound) {
    const SceneFrame f = m_player->render_pose(pose, time_s);
    const UltrasoundFrame& image = *f.image;
    out.plane = image.plane;
    out.grey = image.grey;
    out.stats = image.stats;
    out.contact_nodes = f.contact_nodes;
    out.deform_seconds = f.deform_seconds;
    out.slice_seconds = image.slice_seconds;
    out.acoustic_seconds = image.acoustic_seconds;
    out.display_seconds = image.display_seconds;
    ids = image.element_ids;
  } else {
    const SceneFrame f = m_player->deform_to(pose, time_s);
    out.contact_nodes = f.contact_nodes;
    out.deform_seconds = f.deform_seconds;
    if (!m_slicer) m_slicer = std::make_unique<Slicer>(m_player->mesh(), m_player->volume());
    Probe probe = m_player->scene().probe;
    probe.pose = pose;
    out.plane = probe.image_plane();
    settings.window.validate("volume slice window");
    const DisplayWindow window = settings.window.display();
    SliceOptions options;
    options.interpolation = source_kind(m_player->scene().source).slice_interpolation;
    options.element_ids = true;
    options.background =
        window.low;  // beyond the mesh or the volume is black, as a viewer shows what lies beyond the data
    const auto start = std::chrono::steady_clock::now();
    out.stats = m_slicer->slice(out.plane, m_player->deformed_nodes(), options, m_slice);
    out.slice_seconds = seconds_since(start);
    const auto display_start = std::chrono::steady_clock::now();
    out.grey = windowed_grey(m_slice.intensity, window, "volume slice window");
    out.display_seconds = seconds_since(display_start);
    ids = m_slice.element_ids;
  }
  out.width = static_cast<int>(out.plane.size[0]);
  out.height = static_cast<int>(out.plane.size[1]);
  const auto start = std::chrono::steady_clock::now();
  out.rgba = compose_rgba(out.width, out.height, out.grey, ids, out.stats.first_inverted, settings.overlays);
  out.display_seconds += seconds_since(start);
  out.deformed.assign(m_player->deformed_nodes().begin(), m_player->deformed_nodes().end());
  return out;
}

}  // namespace warpslice::probe_demo
