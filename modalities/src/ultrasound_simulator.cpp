#include "warpslice/modalities/ultrasound_simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/parallel.hpp"

namespace warpslice {
namespace {

constexpr int kHuMin = -1024, kHuMax = 3071;  // CT's 12-bit range
constexpr std::int64_t kRowChunk = 16;
constexpr double kDbPerNeper = 8.685889638065036;  // 20 / ln 10

// exp(-x) for the small x of one depth step (x <= 0.5: Horner on the series, relative error
// below 2e-8), std::exp beyond: the march takes one per sample, and most are tiny.
inline double exp_minus(double x) {
  if (x > 0.5) return std::exp(-x);
  return 1.0 -
         x * (1.0 -
              x / 2 * (1.0 - x / 3 * (1.0 - x / 4 * (1.0 - x / 5 * (1.0 - x / 6 * (1.0 - x / 7 * (1.0 - x / 8)))))));
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The mask grown by one pixel in every direction (8-neighbourhood), so that bilinear lookups
// along scan lines at the field of view's edges read sampled pixels.
PixelMask grown_by_one(const PixelMask& mask) {
  return PixelMask::from_predicate(mask.width(), mask.height(), [&](std::int64_t i, std::int64_t j) {
    for (std::int64_t dj = -1; dj <= 1; ++dj)
      for (std::int64_t di = -1; di <= 1; ++di)
        if (mask.contains(i + di, j + dj)) return true;
    return false;
  });
}

template <class Visit>
void for_each_pixel(const PixelMask& mask, int threads, Visit&& visit) {
  parallel_for(mask.height(), threads, kRowChunk, [&](std::int64_t row_begin, std::int64_t row_end) {
    for (std::int64_t j = row_begin; j < row_end; ++j)
      for (const PixelMask::Span span : mask.row(j))
        for (std::int64_t i = span.begin; i < span.end; ++i) visit(static_cast<std::size_t>(j * mask.width() + i));
  });
}

}  // namespace

UltrasoundSimulator::Lookup UltrasoundSimulator::Lookup::bilinear(double x, double y, std::int64_t width,
                                                                  std::int64_t height, std::int64_t column,
                                                                  std::int64_t row) {
  const double cx = std::clamp(x, 0.0, static_cast<double>(width - 1));
  const double cy = std::clamp(y, 0.0, static_cast<double>(height - 1));
  const std::int64_t i = std::min<std::int64_t>(static_cast<std::int64_t>(cx), std::max<std::int64_t>(0, width - 2));
  const std::int64_t j = std::min<std::int64_t>(static_cast<std::int64_t>(cy), std::max<std::int64_t>(0, height - 2));
  Lookup l;
  l.index = static_cast<std::int32_t>(j * row + i * column);
  l.step_x = i + 1 < width ? static_cast<std::int32_t>(column) : 0;
  l.step_y = j + 1 < height ? static_cast<std::int32_t>(row) : 0;
  l.tx = static_cast<float>(cx - static_cast<double>(i));
  l.ty = static_cast<float>(cy - static_cast<double>(j));
  return l;
}

UltrasoundSimulator::UltrasoundSimulator(const Mesh& mesh, const Volume& echo, const Probe& probe,
                                         UltrasoundSettings settings)
    : UltrasoundSimulator(mesh, Source::Echo, {&echo}, nullptr, TissueTable::defaults(), probe, std::move(settings)) {}

UltrasoundSimulator::UltrasoundSimulator(const Mesh& mesh, const Volume& anatomy, AnatomyKind kind,
                                         const Volume& speckle, TissueTable tissues, const Probe& probe,
                                         UltrasoundSettings settings)
    : UltrasoundSimulator(mesh, kind == AnatomyKind::Ct ? Source::Ct : Source::Labels,
                          kind == AnatomyKind::Ct ? std::vector<const Volume*>{&speckle, &anatomy}
                                                  : std::vector<const Volume*>{&speckle},
                          kind == AnatomyKind::Labels ? &anatomy : nullptr, std::move(tissues), probe,
                          std::move(settings)) {}

UltrasoundSimulator::~UltrasoundSimulator() = default;

UltrasoundSimulator::UltrasoundSimulator(const Mesh& mesh, Source source, std::vector<const Volume*> volumes,
                                         const Volume* labels, TissueTable tissues, const Probe& probe,
                                         UltrasoundSettings settings)
    : m_mesh(mesh),
      m_source(source),
      m_probe(probe),
      m_settings(std::move(settings)),
      m_tissues(std::move(tissues)),
      m_scan(probe, m_settings.scan_lines) {
  m_settings.beam.validate("ultrasound");
  m_tissues.validate("tissue table");
  const AcousticSettings& a = m_settings.acoustic;
  if (!std::isfinite(a.frequency_mhz) || !(a.frequency_mhz > 0) || !std::isfinite(a.reflection_gain) ||
      a.reflection_gain < 0 || !std::isfinite(a.scatter_gain) || a.scatter_gain < 0 ||
      !std::isfinite(a.pulse_length_mm) || a.pulse_length_mm < 0 || a.pulse_length_mm > 20)
    throw InputError(
        fmt::format("ultrasound: frequency_mhz must be positive, the gains >= 0 and the pulse length in "
                    "[0, 20] mm, got {} MHz, reflection {}, scatter {}, pulse {} mm",
                    a.frequency_mhz, a.reflection_gain, a.scatter_gain, a.pulse_length_mm));
  m_fov = m_probe.field_of_view();
  m_sampled = source == Source::Echo ? m_fov : grown_by_one(m_fov);
  const std::int64_t width = m_fov.width(), height = m_fov.height();
  const auto n = static_cast<std::size_t>(width * height);
  const Probe::Grid grid = m_probe.grid();
  const double s = m_probe.spacing_mm;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  m_depth.assign(n, nan);
  std::vector<float> line(n, nan);
  for (std::int64_t j = 0; j < height; ++j)
    for (const PixelMask::Span span : m_sampled.row(j))
      for (std::int64_t i = span.begin; i < span.end; ++i) {
        const Vec2 b = m_scan.beam_coordinates(static_cast<double>(i - grid.centre_column) * s,
                                               static_cast<double>(j + grid.first_row) * s);
        line[static_cast<std::size_t>(j * width + i)] = static_cast<float>(b.x());
        m_depth[static_cast<std::size_t>(j * width + i)] = static_cast<float>(std::max(0.0, b.y()));
      }
  m_line = std::move(line);

  // Samples: the central one first (it covers every sampled pixel and starts the sums).
  const std::vector<double> offsets = m_settings.beam.offsets(m_probe.depth_mm);
  m_offsets.push_back(0.0);
  for (double o : offsets)
    if (o != 0.0) m_offsets.push_back(o);
  m_weight_sum.assign(n, 0.0f);
  for (double offset : m_offsets) {
    std::vector<float> w(n, 0.0f);
    for_each_pixel(m_sampled, 1, [&](std::size_t p) {
      w[p] = static_cast<float>(m_settings.beam.weight(offset, m_depth[p]));
      m_weight_sum[p] += w[p];
    });
    m_sample_masks.push_back(
        offset == 0.0 ? m_sampled : PixelMask::from_predicate(width, height, [&](std::int64_t i, std::int64_t j) {
          return w[static_cast<std::size_t>(j * width + i)] > 0.0f;
        }));
    m_weights.push_back(std::move(w));
  }

  m_slicer = std::make_unique<Slicer>(mesh, std::move(volumes));
  if (source == Source::Ct) {
    for (int hu = kHuMin; hu <= kHuMax; ++hu) m_lut.push_back(m_tissues.at_hu(hu));
  }
  if (source == Source::Labels) {
    // Every label value present must be an integer the table knows.
    const auto [lo, hi] = labels->value_range();
    if (!(hi - lo <= 65535.0) || !(lo >= -1e6f) || !(hi <= 1e6f))
      throw InputError(fmt::format("label volume: values span {} to {}; a label volume holds small integers", lo, hi));
    m_label_min = static_cast<int>(std::floor(lo));
    std::vector<bool> present(static_cast<std::size_t>(static_cast<int>(std::floor(hi)) - m_label_min + 1), false);
    const VolumeGeometry& g = labels->geometry();
    for (std::int64_t k = 0; k < g.size[2]; ++k)
      for (std::int64_t j = 0; j < g.size[1]; ++j)
        for (std::int64_t i = 0; i < g.size[0]; ++i) {
          const float v = labels->value(i, j, k);
          if (v != std::floor(v))
            throw InputError(
                fmt::format("label volume: voxel ({}, {}, {}) holds {}, not an integer label", i, j, k, v));
          present[static_cast<std::size_t>(static_cast<int>(v) - m_label_min)] = true;
        }
    for (std::size_t l = 0; l < present.size(); ++l)
      m_lut.push_back(present[l] ? m_tissues.label(static_cast<int>(l) + m_label_min, "label volume")
                                 : m_tissues.outside);
    m_label_slicer = std::make_unique<Slicer>(mesh, *labels);
  }
  if (source != Source::Echo) {
    // Pixels never sampled read as what lies outside the mesh.
    m_sum[0].assign(n, static_cast<float>(m_tissues.outside.impedance_mrayl));
    m_sum[1].assign(n, static_cast<float>(m_tissues.outside.attenuation_db_cm_mhz));
    m_sum[2].assign(n, 0.0f);
    m_central_speckle.assign(n, 0.0f);
    m_depth_samples = static_cast<std::int64_t>(std::floor(m_probe.depth_mm / s + 1e-9)) + 1;
    if (m_scan.num_lines() * m_depth_samples > ImagePlane::kMaxPixels)
      throw InputError(
          fmt::format("ultrasound: {} scan lines x {} depth samples is over the limit of {}; use fewer "
                      "scan_lines or a coarser spacing",
                      m_scan.num_lines(), m_depth_samples, ImagePlane::kMaxPixels));
    const auto polar = static_cast<std::size_t>(m_scan.num_lines() * m_depth_samples);
    m_transmitted.assign(polar, 0.0f);
    m_reflected.assign(polar, 0.0f);
    // The geometry is fixed: where each scan-line sample falls among the pixels, and each pixel
    // among the scan-line samples, is found once.
    m_march_lookup.resize(polar);
    for (std::int64_t l = 0; l < m_scan.num_lines(); ++l) {
      const Vec2 start = m_scan.point_on_line(static_cast<double>(l), 0.0);
      const Vec2 step = s * m_scan.direction(static_cast<double>(l));
      for (std::int64_t k = 0; k < m_depth_samples; ++k) {
        const Vec2 q = start + static_cast<double>(k) * step;
        m_march_lookup[static_cast<std::size_t>(l * m_depth_samples + k)] =
            Lookup::bilinear(q.x() / s + static_cast<double>(grid.centre_column),
                             q.y() / s - static_cast<double>(grid.first_row), width, height, 1, width);
      }
    }
    m_scan_conversion.resize(n);
    for_each_pixel(m_fov, 1, [&](std::size_t p) {
      // Rows of the polar arrays are lines, columns depth samples.
      m_scan_conversion[p] = Lookup::bilinear(static_cast<double>(m_depth[p]) / s, static_cast<double>(m_line[p]),
                                              m_depth_samples, m_scan.num_lines(), 1, m_depth_samples);
    });
  } else {
    m_sum[0].assign(n, 0.0f);
  }
  m_gains = m_settings.display.gain_map(m_depth);
  m_frame.envelope.assign(n, 0.0f);
  m_frame.grey.assign(n, m_settings.display.background());
}

void UltrasoundSimulator::set_display(DisplayChain display) {
  m_settings.display = std::move(display);
  m_gains = m_settings.display.gain_map(m_depth);
}

void UltrasoundSimulator::accumulate_sample(int k, const SliceImage& image, const SliceImage* labels) {
  const std::vector<float>& w = m_weights[static_cast<std::size_t>(k)];
  const bool first = k == 0;
  const std::int32_t* ids = image.element_ids.data();
  if (m_source == Source::Echo) {
    float* sum = m_sum[0].data();
    const float* v = image.intensity.data();
    for_each_pixel(m_sample_masks[static_cast<std::size_t>(k)], m_settings.threads, [&](std::size_t p) {
      const float value = ids[p] >= 0 ? w[p] * v[p] : 0.0f;
      sum[p] = first ? value : sum[p] + value;
    });
    return;
  }
  float* impedance = m_sum[0].data();
  float* attenuation = m_sum[1].data();
  float* scatter = m_sum[2].data();
  float* central_speckle = m_central_speckle.data();
  const float* speckle = image.intensity.data();
  const float* anatomy = m_source == Source::Ct ? image.further_intensities[0].data() : labels->intensity.data();
  const TissueProperties& outside = m_tissues.outside;
  const auto lut_size = static_cast<long>(m_lut.size());
  const long lut_offset = m_source == Source::Ct ? -kHuMin : -m_label_min;
  for_each_pixel(m_sample_masks[static_cast<std::size_t>(k)], m_settings.threads, [&](std::size_t p) {
    const TissueProperties* t = &outside;
    float sp = 0.0f;
    if (ids[p] >= 0) {
      // Clamped to the table: CT to its 12-bit range; labels to theirs (a rest position beyond
      // the label volume's voxel centres reads its background 0, so label 0 if it has one).
      const long raw = std::lround(std::clamp(anatomy[p], -1e6f, 1e6f)) + lut_offset;
      t = &m_lut[static_cast<std::size_t>(std::clamp(raw, 0L, lut_size - 1))];
      sp = speckle[p];
    }
    const float z = w[p] * static_cast<float>(t->impedance_mrayl);
    const float alpha = w[p] * static_cast<float>(t->attenuation_db_cm_mhz);
    const float e = w[p] * static_cast<float>(t->echogenicity);
    if (first)
      impedance[p] = z, attenuation[p] = alpha, scatter[p] = e, central_speckle[p] = sp;
    else
      impedance[p] += z, attenuation[p] += alpha, scatter[p] += e;
  });
}

void UltrasoundSimulator::march_scan_lines() {
  const double s = m_probe.spacing_mm;
  const std::int64_t depth_samples = m_depth_samples;
  // Round trip, Np per mm per (dB/cm/MHz): 2 f / (8.686 dB/Np) / (10 mm/cm).
  const double round_trip = 2.0 * m_settings.acoustic.frequency_mhz / kDbPerNeper / 10.0 * s;
  const float* impedance = m_sum[0].data();
  const float* attenuation = m_sum[1].data();
  // The pulse's envelope in depth samples, peak 1 (a lone interface keeps its |r|).
  const double sigma = m_settings.acoustic.pulse_length_mm / (2.0 * std::sqrt(2.0 * std::numbers::ln2)) / s;
  const std::int64_t radius = sigma > 0 ? static_cast<std::int64_t>(std::ceil(3.0 * sigma)) : 0;
  std::vector<double> pulse(static_cast<std::size_t>(2 * radius + 1), 1.0);
  for (std::int64_t t = -radius; t <= radius; ++t)
    pulse[static_cast<std::size_t>(t + radius)] = sigma > 0 ? std::exp(-0.5 * double(t * t) / (sigma * sigma)) : 1.0;
  parallel_for(m_scan.num_lines(), m_settings.threads, 8, [&](std::int64_t line_begin, std::int64_t line_end) {
    std::vector<double> echo(static_cast<std::size_t>(depth_samples));
    for (std::int64_t l = line_begin; l < line_end; ++l) {
      double amplitude = 1.0, previous_z = 0.0, previous_alpha = 0.0;
      float* transmitted = m_transmitted.data() + l * depth_samples;
      float* reflected = m_reflected.data() + l * depth_samples;
      const Lookup* lookup = m_march_lookup.data() + l * depth_samples;
      for (std::int64_t k = 0; k < depth_samples; ++k) {
        const double z = lookup[k].interpolate(impedance), alpha = lookup[k].interpolate(attenuation);
        double r = 0.0, passed = 1.0;
        if (k > 0) {
          r = (z - previous_z) / (z + previous_z);
          passed = exp_minus(round_trip * 0.5 * (alpha + previous_alpha));
        }
        echo[static_cast<std::size_t>(k)] = amplitude * passed * std::abs(r);
        amplitude *= passed * (1.0 - r * r);
        transmitted[k] = static_cast<float>(amplitude);
        previous_z = z, previous_alpha = alpha;
      }
      // Each echo as long as the pulse: a peak-1 Gaussian along the line.
      for (std::int64_t k = 0; k < depth_samples; ++k) {
        double sum = 0.0;
        const std::int64_t lo = std::max<std::int64_t>(0, k - radius), hi = std::min(depth_samples - 1, k + radius);
        for (std::int64_t q = lo; q <= hi; ++q)
          sum += pulse[static_cast<std::size_t>(q - k + radius)] * echo[static_cast<std::size_t>(q)];
        reflected[k] = static_cast<float>(sum);
      }
    }
  });
}

const UltrasoundFrame& UltrasoundSimulator::render(const ProbePose& pose, std::span<const Vec3> deformed_nodes) {
  m_probe.pose = pose;
  const ImagePlane plane = m_probe.image_plane();
  const Vec3 normal = plane.normal();
  SliceOptions options;
  options.interpolation = m_settings.interpolation;
  options.element_ids = true;
  options.threads = m_settings.threads;
  options.quadratic_undeforming = m_settings.quadratic_undeforming;
  double slice_seconds = 0.0;
  for (std::size_t k = 0; k < m_offsets.size(); ++k) {
    const auto slice_start = std::chrono::steady_clock::now();
    ImagePlane sample = plane;
    sample.origin = plane.origin + m_offsets[k] * normal;
    options.field_of_view = &m_sample_masks[k];
    options.interpolation = k == 0 ? m_settings.interpolation : m_settings.off_plane_interpolation;
    const SliceStats stats = m_slicer->slice(sample, deformed_nodes, options, m_image);
    if (m_label_slicer) {
      SliceOptions nearest = options;
      nearest.interpolation = Interpolation::Nearest;
      nearest.element_ids = false;
      m_label_slicer->slice(sample, deformed_nodes, nearest, m_label_image);
    }
    slice_seconds += seconds_since(slice_start);
    // One plane of an echo volume is the slice itself: the slicer already gives 0 outside the mesh
    // and outside the field of view.
    if (m_source == Source::Echo && m_offsets.size() == 1)
      m_frame.envelope.swap(m_image.intensity);
    else
      accumulate_sample(static_cast<int>(k), m_image, m_label_slicer ? &m_label_image : nullptr);
    if (k == 0) {
      m_frame.stats = stats;
      m_frame.element_ids.swap(m_image.element_ids);  // the slicer refills its buffer next time
    }
  }
  const auto acoustic_start = std::chrono::steady_clock::now();
  float* envelope = m_frame.envelope.data();
  const float* weight_sum = m_weight_sum.data();
  if (m_source == Source::Echo && m_offsets.size() == 1) {
    // Already in the envelope.
  } else if (m_source == Source::Echo) {
    const float* sum = m_sum[0].data();
    for_each_pixel(m_fov, m_settings.threads, [&](std::size_t p) { envelope[p] = sum[p] / weight_sum[p]; });
  } else {
    for (auto& sum : m_sum) {
      if (sum.empty()) continue;
      float* f = sum.data();
      for_each_pixel(m_sampled, m_settings.threads, [&](std::size_t p) { f[p] /= weight_sum[p]; });
    }
    march_scan_lines();
    const double scatter_gain = m_settings.acoustic.scatter_gain, reflection_gain = m_settings.acoustic.reflection_gain;
    const float* echogenicity = m_sum[2].data();
    const float* speckle = m_central_speckle.data();
    const float* transmitted = m_transmitted.data();
    const float* reflected = m_reflected.data();
    for_each_pixel(m_fov, m_settings.threads, [&](std::size_t p) {
      const Lookup& polar = m_scan_conversion[p];
      envelope[p] = static_cast<float>(polar.interpolate(transmitted) * scatter_gain * echogenicity[p] * speckle[p] +
                                       reflection_gain * polar.interpolate(reflected));
    });
  }
  m_frame.acoustic_seconds = seconds_since(acoustic_start);
  const auto display_start = std::chrono::steady_clock::now();
  m_settings.display.apply_with_gains(m_frame.envelope, m_gains, m_fov, m_frame.grey, m_settings.threads);
  m_frame.display_seconds = seconds_since(display_start);
  m_frame.slice_seconds = slice_seconds;
  m_frame.plane = plane;
  return m_frame;
}

}  // namespace warpslice
