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
      if (axis == 0)
        start = l * size[0];
      else if (axis == 1)
        start = (l / size[0]) * size[0] * size[1] + l % size[0];
      else
        start = l;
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

Volume make_speckle_envelope(const SpeckleVolumeOptions& options) {
  const VolumeGeometry& g = options.geometry;
  g.validate("speckle volume");
  for (int a = 0; a < 3; ++a)
    if (!(options.psf_sigma[a] > 0.0))
      throw InputError(fmt::format("speckle volume: PSF sigma must be positive, got ({}, {}, {})", options.psf_sigma[0],
                                   options.psf_sigma[1], options.psf_sigma[2]));
  auto report = [&](double f) {
    if (options.progress) options.progress(f);
  };

  // Scatterers: circular complex Gaussian amplitudes (fully developed speckle) in a fraction
  // `density` of the voxels, scaled by the echogenicity there. Each z-slab draws from its own
  // seeded stream, so the result does not depend on the thread count.
  const std::int64_t slab = g.size[0] * g.size[1];
  std::vector<std::complex<float>> field(static_cast<std::size_t>(g.num_voxels()));
  std::vector<std::string> bad(static_cast<std::size_t>(g.size[2]));
  parallel_for(g.size[2], 0, 1, [&](std::int64_t k0, std::int64_t k1) {
    for (std::int64_t k = k0; k < k1; ++k) {
      std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(k));
      std::normal_distribution<float> normal(0.0f, 1.0f);
      std::uniform_real_distribution<double> uniform(0.0, 1.0);
      for (std::int64_t j = 0; j < g.size[1]; ++j)
        for (std::int64_t i = 0; i < g.size[0]; ++i) {
          const Vec3 x = g.world_from_index(Vec3(double(i), double(j), double(k)));
          const double echo = options.echogenicity(x), density = options.scatterer_density(x);
          if (!(echo >= 0.0 && std::isfinite(echo)) || !(density > 0.0 && density <= 1.0)) {
            if (bad[k].empty())
              bad[k] = fmt::format(
                  "speckle volume: at voxel ({}, {}, {}) the echogenicity is {} and the scatterer "
                  "density {}: need echogenicity >= 0 and density in (0, 1]",
                  i, j, k, echo, density);
            continue;
          }
          const float re = normal(rng), im = normal(rng);
          const bool scatters = density >= 1.0 || uniform(rng) < density;
          const auto amplitude = static_cast<float>(scatters ? echo / std::sqrt(density) : 0.0);
          field[k * slab + j * g.size[0] + i] = amplitude * std::complex<float>(re, im);
        }
    }
  });
  for (const std::string& message : bad)
    if (!message.empty()) throw InputError(message);
  report(0.25);
  for (int a = 0; a < 3; ++a) {
    convolve_axis(field, g.size, a, gaussian_kernel(options.psf_sigma[a] / g.spacing[a]));
    report(0.25 + 0.2 * (a + 1));
  }

  // The median envelope (robust to the echogenicity mix) becomes 1.
  std::vector<float> envelope(field.size());
  for (std::size_t n = 0; n < field.size(); ++n) envelope[n] = std::abs(field[n]);
  field = {};
  std::vector<float> sample;
  const std::size_t step = std::max<std::size_t>(1, envelope.size() / 200000);
  for (std::size_t n = 0; n < envelope.size(); n += step) sample.push_back(envelope[n]);
  std::nth_element(sample.begin(), sample.begin() + sample.size() / 2, sample.end());
  const double median = double(sample[sample.size() / 2]);
  const float scale = median > 0 ? static_cast<float>(1.0 / median) : 1.0f;
  for (float& e : envelope) e *= scale;
  report(1.0);
  return Volume(g, std::move(envelope), "speckle volume");
}

DisplayChain speckle_volume_display() {
  return DisplayChain({OverallGain{0.45 * 50.0 - 50.0}, LogCompression{50.0}, GreyMap{}}, 0, "speckle volume display");
}

Volume make_speckle_volume(const SpeckleVolumeOptions& options, const DisplayChain& display) {
  const Volume envelope = make_speckle_envelope(options);
  const auto& e = std::get<std::vector<float>>(envelope.voxels());
  std::vector<std::uint8_t> voxels(e.size());
  parallel_for(static_cast<std::int64_t>(e.size()), 0, 1 << 16, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t n = begin; n < end; ++n) voxels[n] = display.grey(e[n], 0.0);
  });
  return Volume(envelope.geometry(), std::move(voxels), "speckle volume");
}

}  // namespace warpslice
