#include "warpslice/modalities/speckle_volume.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <fmt/format.h>

#include "warpslice/core/error.hpp"
#include "warpslice/core/parallel.hpp"

namespace warpslice {
namespace {

std::vector<float> gaussian_kernel(double sigma_voxels) {
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_voxels)));
  std::vector<float> k(2 * radius + 1);
  double sum = 0.0;
  for (int t = -radius; t <= radius; ++t) {
    const double w = std::exp(-0.5 * t * t / (sigma_voxels * sigma_voxels));
    k[t + radius] = static_cast<float>(w);
    sum += w;
  }
  for (float& w : k) w = static_cast<float>(w / sum);
  return k;
}

// Convolves every line of the grid along `axis` with `kernel` (zero outside the grid).
void convolve_axis(std::vector<std::complex<float>>& data, const Index3& size, int axis,
                   const std::vector<float>& kernel) {
  const std::int64_t stride = axis == 0 ? 1 : axis == 1 ? size[0] : size[0] * size[1];
  const std::int64_t n = size[axis];
  const std::int64_t lines = size[0] * size[1] * size[2] / n;
  const auto radius = static_cast<std::int64_t>(kernel.size() / 2);
  parallel_for(lines, 0, 64, [&](std::int64_t begin, std::int64_t end) {
    std::vector<std::complex<float>> line(n);
    for (std::int64_t l = begin; l < end; ++l) {
      // Line l starts at the l-th grid point whose coordinate along `axis` is zero.
      std::int64_t start;
      if (axis == 0) start = l * size[0];
      else if (axis == 1) start = (l / size[0]) * size[0] * size[1] + l % size[0];
      else start = l;
      for (std::int64_t t = 0; t < n; ++t) line[t] = data[start + t * stride];
      for (std::int64_t t = 0; t < n; ++t) {
        std::complex<float> acc = 0;
        const std::int64_t lo = std::max<std::int64_t>(0, t - radius);
        const std::int64_t hi = std::min<std::int64_t>(n - 1, t + radius);
        for (std::int64_t s = lo; s <= hi; ++s) acc += kernel[s - t + radius] * line[s];
        data[start + t * stride] = acc;
      }
    }
  });
}

}  // namespace

Volume make_speckle_volume(const SpeckleVolumeOptions& options) {
  const VolumeGeometry& g = options.geometry;
  g.validate("speckle volume");
  for (int a = 0; a < 3; ++a)
    if (!(options.psf_sigma[a] > 0.0))
      throw InputError(fmt::format("speckle volume: PSF sigma must be positive, got ({}, {}, {})",
                                   options.psf_sigma[0], options.psf_sigma[1], options.psf_sigma[2]));
  if (!(options.dynamic_range_db > 0.0) || !(options.median_grey > 0.0 && options.median_grey < 1.0))
    throw InputError("speckle volume: the dynamic range must be positive and median_grey inside (0, 1)");
  auto report = [&](double f) {
    if (options.progress) options.progress(f);
  };

  // Scatterers: one per voxel, circular complex Gaussian amplitude (fully developed speckle),
  // scaled by the echogenicity there. Each z-slab draws from its own seeded stream, so the result
  // does not depend on the thread count.
  const std::int64_t slab = g.size[0] * g.size[1];
  std::vector<std::complex<float>> field(static_cast<std::size_t>(g.num_voxels()));
  parallel_for(g.size[2], 0, 1, [&](std::int64_t k0, std::int64_t k1) {
    for (std::int64_t k = k0; k < k1; ++k) {
      std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(k));
      std::normal_distribution<float> normal(0.0f, 1.0f);
      for (std::int64_t j = 0; j < g.size[1]; ++j)
        for (std::int64_t i = 0; i < g.size[0]; ++i) {
          const Vec3 x = g.world_from_index(Vec3(double(i), double(j), double(k)));
          const auto amplitude = static_cast<float>(options.echogenicity(x));
          const float re = normal(rng), im = normal(rng);
          field[k * slab + j * g.size[0] + i] = amplitude * std::complex<float>(re, im);
        }
    }
  });
  report(0.25);
  for (int a = 0; a < 3; ++a) {
    convolve_axis(field, g.size, a, gaussian_kernel(options.psf_sigma[a] / g.spacing[a]));
    report(0.25 + 0.2 * (a + 1));
  }

  // Envelope and log compression. The median envelope (robust to the echogenicity mix) is
  // placed at `median_grey` of the display range, as a scanner's gain control would.
  std::vector<float> envelope(field.size());
  for (std::size_t n = 0; n < field.size(); ++n) envelope[n] = std::abs(field[n]);
  field = {};
  std::vector<float> sample;
  const std::size_t step = std::max<std::size_t>(1, envelope.size() / 200000);
  for (std::size_t n = 0; n < envelope.size(); n += step) sample.push_back(envelope[n]);
  std::nth_element(sample.begin(), sample.begin() + sample.size() / 2, sample.end());
  const double median = std::max(1e-30, double(sample[sample.size() / 2]));
  const double reference = median * std::pow(10.0, (1.0 - options.median_grey) * options.dynamic_range_db / 20.0);
  std::vector<std::uint8_t> voxels(envelope.size());
  for (std::size_t n = 0; n < envelope.size(); ++n) {
    const double db = 20.0 * std::log10(std::max(1e-30, double(envelope[n])) / reference);
    const double level = std::clamp((db + options.dynamic_range_db) / options.dynamic_range_db, 0.0, 1.0);
    voxels[n] = static_cast<std::uint8_t>(std::lround(255.0 * level));
  }
  report(1.0);
  return Volume(g, std::move(voxels), "speckle volume");
}

}  // namespace warpslice
