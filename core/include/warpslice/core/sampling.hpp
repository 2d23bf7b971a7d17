#pragma once
// Nearest, trilinear and tricubic (Catmull-Rom) samplers over a voxel grid, addressed by
// continuous voxel index.
// A continuous index outside [0, n-1] on any axis (or NaN) samples the background value.
#include <algorithm>
#include <array>
#include <cstdint>
#include <type_traits>
#include <variant>

#include "warpslice/core/named_values.hpp"
#include "warpslice/core/volume.hpp"

namespace warpslice {

enum class Interpolation { Nearest, Linear, Cubic };

/// What files, command lines and Python call each interpolation ("linear" is trilinear, "cubic"
/// Catmull-Rom).
inline constexpr std::array<NamedValue<Interpolation>, 3> kInterpolationNames{
    {{"nearest", Interpolation::Nearest}, {"linear", Interpolation::Linear}, {"cubic", Interpolation::Cubic}}};

/// "nearest", "linear" or "cubic".
constexpr const char* interpolation_name(Interpolation interpolation) {
  return name_of(kInterpolationNames, interpolation);
}

/// The kernels that sample a row of pixels for the slicer and affine_reslice: the fastest this
/// CPU has (Best: AVX2 for nearest and trilinear where the CPU has it), or the plain scalar loop.
/// Both give bit-identical images; Scalar is there to compare against. The environment variable
/// WARPSLICE_SPAN_KERNEL=scalar chooses it at start-up.
enum class SpanKernel { Best, Scalar };
void set_span_kernel(SpanKernel kernel);
SpanKernel span_kernel();
/// What Best runs on this CPU for nearest and trilinear spans: "avx2" or "scalar".
const char* best_span_kernel_name();

namespace detail {

struct GridAxes {
  std::int64_t n[3];
  std::int64_t stride[3];
  double last[3];  // n - 1 as double: the largest valid continuous index
  explicit GridAxes(const Index3& size) {
    std::int64_t s = 1;
    for (int a = 0; a < 3; ++a) {
      n[a] = size[a];
      stride[a] = s;
      s *= size[a];
      last[a] = static_cast<double>(size[a] - 1);
    }
  }
  bool inside(double x, double y, double z) const {
    return x >= 0.0 && x <= last[0] && y >= 0.0 && y <= last[1] && z >= 0.0 && z <= last[2];
  }
};

}  // namespace detail

template <class Voxel>
struct NearestSampler {
  using voxel_type = Voxel;
  const Voxel* data;
  detail::GridAxes axes;
  float background;

  [[gnu::always_inline]] float operator()(double x, double y, double z) const {
    if (!axes.inside(x, y, z)) return background;
    // Halves round up; indices are non-negative here, so truncation after +0.5 is floor(x + 0.5).
    const auto i = static_cast<std::int64_t>(x + 0.5);
    const auto j = static_cast<std::int64_t>(y + 0.5);
    const auto k = static_cast<std::int64_t>(z + 0.5);
    return static_cast<float>(data[i + j * axes.stride[1] + k * axes.stride[2]]);
  }
};

template <class Voxel>
struct TrilinearSampler {
  using voxel_type = Voxel;
  const Voxel* data;
  detail::GridAxes axes;
  float background;

  [[gnu::always_inline]] float operator()(double x, double y, double z) const {
    if (!axes.inside(x, y, z)) return background;
    std::int64_t base[3];
    double frac[3];
    std::int64_t step[3];
    const double c[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
      auto i = static_cast<std::int64_t>(c[a]);  // c >= 0, so truncation is floor
      if (i >= axes.n[a] - 1) i = axes.n[a] > 1 ? axes.n[a] - 2 : 0;
      base[a] = i;
      frac[a] = c[a] - static_cast<double>(i);
      step[a] = axes.n[a] > 1 ? axes.stride[a] : 0;
    }
    const Voxel* p = data + base[0] + base[1] * axes.stride[1] + base[2] * axes.stride[2];
    const double c00 = p[0] + frac[0] * (double(p[step[0]]) - double(p[0]));
    const double c10 = p[step[1]] + frac[0] * (double(p[step[1] + step[0]]) - double(p[step[1]]));
    const double c01 = p[step[2]] + frac[0] * (double(p[step[2] + step[0]]) - double(p[step[2]]));
    const double c11 =
        p[step[2] + step[1]] + frac[0] * (double(p[step[2] + step[1] + step[0]]) - double(p[step[2] + step[1]]));
    const double c0 = c00 + frac[1] * (c10 - c00);
    const double c1 = c01 + frac[1] * (c11 - c01);
    return static_cast<float>(c0 + frac[2] * (c1 - c0));
  }
};

/// Tricubic convolution with the Catmull-Rom kernel (Keys' a = -1/2): interpolating (exact at voxel
/// centres, no prefilter), exact for quadratic intensities away from the border, C1. Like every
/// cubic it overshoots at steps (a CT bone edge rings by up to about 7 % of the step). The 4^3
/// neighbourhood is clamped to the grid (the border voxel repeats) where it leaves it; past the
/// hull of voxel centres the background is sampled, as for the other samplers.
template <class Voxel>
struct CatmullRomSampler {
  using voxel_type = Voxel;
  const Voxel* data;
  detail::GridAxes axes;
  float background;

  static void weights(double t, double w[4]) {
    w[0] = t * (-0.5 + t * (1.0 - 0.5 * t));
    w[1] = 1.0 + t * t * (-2.5 + 1.5 * t);
    w[2] = t * (0.5 + t * (2.0 - 1.5 * t));
    w[3] = t * t * (-0.5 + 0.5 * t);
  }

  [[gnu::always_inline]] float operator()(double x, double y, double z) const {
    if (!axes.inside(x, y, z)) return background;
    const double c[3] = {x, y, z};
    double w[3][4];
    std::int64_t offset[3][4];
    for (int a = 0; a < 3; ++a) {
      auto i = static_cast<std::int64_t>(c[a]);  // c >= 0, so truncation is floor
      if (i >= axes.n[a] - 1) i = axes.n[a] > 1 ? axes.n[a] - 2 : 0;
      weights(c[a] - static_cast<double>(i), w[a]);
      for (int k = 0; k < 4; ++k) {
        const std::int64_t at = std::clamp<std::int64_t>(i - 1 + k, 0, axes.n[a] - 1);
        offset[a][k] = at * axes.stride[a];
      }
    }
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      double plane = 0.0;
      for (int j = 0; j < 4; ++j) {
        const Voxel* row = data + offset[2][k] + offset[1][j];
        const double line = w[0][0] * double(row[offset[0][0]]) + w[0][1] * double(row[offset[0][1]]) +
                            w[0][2] * double(row[offset[0][2]]) + w[0][3] * double(row[offset[0][3]]);
        plane += w[1][j] * line;
      }
      sum += w[2][k] * plane;
    }
    return static_cast<float>(sum);
  }
};

/// Calls f(sampler) with the concrete sampler for the volume's voxel type and the interpolation:
/// the per-pixel loop inside f is compiled once per combination, with no virtual call.
template <class F>
decltype(auto) with_sampler(const Volume& volume, Interpolation interpolation, float background, F&& f) {
  const detail::GridAxes axes(volume.geometry().size);
  return std::visit(
      [&](const auto& buffer) -> decltype(auto) {
        using Voxel = typename std::decay_t<decltype(buffer)>::value_type;
        if (interpolation == Interpolation::Nearest) return f(NearestSampler<Voxel>{buffer.data(), axes, background});
        if (interpolation == Interpolation::Cubic) return f(CatmullRomSampler<Voxel>{buffer.data(), axes, background});
        return f(TrilinearSampler<Voxel>{buffer.data(), axes, background});
      },
      volume.voxel_data());
}

}  // namespace warpslice
