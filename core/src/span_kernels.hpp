#pragma once
// Span kernels: a row of pixels sampled along a straight line of continuous voxel index,
// at = origin + i * step for i in [begin, end). The scalar kernel calls the sampler pixel by
// pixel; the AVX2 kernels take four pixels at a time for nearest and trilinear sampling.
//
// The AVX2 kernels are bit-identical to the scalar one: the index is formed as x0 + i * dx in
// double, as the scalar loop forms it; the inside test, the truncation and the clamping are the
// same; the eight corners are blended in double in the scalar order with no fused multiply-add
// (this file is compiled with -ffp-contract=off, and the AVX2 target does not enable FMA); the
// double-to-float conversion rounds to nearest in both. tests/core/span_kernel_test.cpp holds
// them to it, voxel type by voxel type.
#include <immintrin.h>

#include <cstdint>
#include <type_traits>

#include "warpslice/core/sampling.hpp"

namespace warpslice::detail {

template <class Sampler>
[[gnu::always_inline]] inline void scalar_span(const Sampler& sampler, double x0, double y0, double z0, double dx,
                                               double dy, double dz, std::int64_t begin, std::int64_t end, float* out) {
  for (std::int64_t i = begin; i < end; ++i) {
    const double di = static_cast<double>(i);
    out[i] = sampler(x0 + di * dx, y0 + di * dy, z0 + di * dz);
  }
}

/// Whether the AVX2 kernels may run: the CPU has AVX2, set_span_kernel has not asked for the
/// scalar one, and every voxel offset of the grid fits the 32-bit lanes they compute offsets in.
bool use_avx2_span(const GridAxes& axes);

// Four consecutive pixels' continuous indices along one axis: origin + (i + lane) * step.
[[gnu::target("avx2")]] inline __m256d lane_coordinates(double origin, double step, std::int64_t i) {
  const __m256d di = _mm256_add_pd(_mm256_set1_pd(static_cast<double>(i)), _mm256_set_pd(3.0, 2.0, 1.0, 0.0));
  return _mm256_add_pd(_mm256_set1_pd(origin), _mm256_mul_pd(di, _mm256_set1_pd(step)));
}

// Lanes whose index lies in [0, last] (false for NaN), as the scalar GridAxes::inside.
[[gnu::target("avx2")]] inline __m256d inside_axis(__m256d c, double last) {
  return _mm256_and_pd(_mm256_cmp_pd(c, _mm256_setzero_pd(), _CMP_GE_OQ), _mm256_cmp_pd(c, _mm256_set1_pd(last), _CMP_LE_OQ));
}

// lo + t * (hi - lo), lane by lane, as the scalar sampler blends.
[[gnu::target("avx2")]] inline __m256d lerp4(__m256d lo, __m256d hi, __m256d t) {
  return _mm256_add_pd(lo, _mm256_mul_pd(t, _mm256_sub_pd(hi, lo)));
}
[[gnu::target("avx2")]] inline __m256d lerp4(const double* lo, const double* hi, __m256d t) {
  return lerp4(_mm256_load_pd(lo), _mm256_load_pd(hi), t);
}

// The lanes' inside mask as a float blend mask: a true lane is an all-ones double, a NaN with
// its sign bit set, which the conversion keeps; blendv reads only the sign.
[[gnu::target("avx2")]] inline __m128 as_float_mask(__m256d inside) { return _mm256_cvtpd_ps(inside); }

template <class Voxel>
[[gnu::target("avx2")]] void nearest_span_avx2(const NearestSampler<Voxel>& s, double x0, double y0, double z0,
                                               double dx, double dy, double dz, std::int64_t begin, std::int64_t end,
                                               float* out) {
  const GridAxes& a = s.axes;
  const __m128i stride1 = _mm_set1_epi32(static_cast<std::int32_t>(a.stride[1]));
  const __m128i stride2 = _mm_set1_epi32(static_cast<std::int32_t>(a.stride[2]));
  const __m256d half = _mm256_set1_pd(0.5);
  std::int64_t i = begin;
  for (; i + 4 <= end; i += 4) {
    __m256d x = lane_coordinates(x0, dx, i), y = lane_coordinates(y0, dy, i), z = lane_coordinates(z0, dz, i);
    const __m256d inside = _mm256_and_pd(_mm256_and_pd(inside_axis(x, a.last[0]), inside_axis(y, a.last[1])),
                                         inside_axis(z, a.last[2]));
    const int mask = _mm256_movemask_pd(inside);
    if (mask == 0) {
      _mm_storeu_ps(out + i, _mm_set1_ps(s.background));
      continue;
    }
    // Outside lanes read voxel 0 (a real one) and are replaced by the background below.
    x = _mm256_and_pd(x, inside), y = _mm256_and_pd(y, inside), z = _mm256_and_pd(z, inside);
    const __m128i ix = _mm256_cvttpd_epi32(_mm256_add_pd(x, half));
    const __m128i iy = _mm256_cvttpd_epi32(_mm256_add_pd(y, half));
    const __m128i iz = _mm256_cvttpd_epi32(_mm256_add_pd(z, half));
    alignas(16) std::int32_t offset[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(offset),
                    _mm_add_epi32(ix, _mm_add_epi32(_mm_mullo_epi32(iy, stride1), _mm_mullo_epi32(iz, stride2))));
    __m128 value = _mm_set_ps(static_cast<float>(s.data[offset[3]]), static_cast<float>(s.data[offset[2]]),
                              static_cast<float>(s.data[offset[1]]), static_cast<float>(s.data[offset[0]]));
    if (mask != 0xF) value = _mm_blendv_ps(_mm_set1_ps(s.background), value, as_float_mask(inside));
    _mm_storeu_ps(out + i, value);
  }
  scalar_span(s, x0, y0, z0, dx, dy, dz, i, end, out);
}

template <class Voxel>
[[gnu::target("avx2")]] void trilinear_span_avx2(const TrilinearSampler<Voxel>& s, double x0, double y0, double z0,
                                                 double dx, double dy, double dz, std::int64_t begin, std::int64_t end,
                                                 float* out) {
  const GridAxes& a = s.axes;
  // The lower corner's largest index per axis: n - 2, or 0 on an axis of one voxel (whose
  // neighbour step is then 0), as the scalar sampler clamps.
  const __m128i top_x = _mm_set1_epi32(static_cast<std::int32_t>(a.n[0] > 1 ? a.n[0] - 2 : 0));
  const __m128i top_y = _mm_set1_epi32(static_cast<std::int32_t>(a.n[1] > 1 ? a.n[1] - 2 : 0));
  const __m128i top_z = _mm_set1_epi32(static_cast<std::int32_t>(a.n[2] > 1 ? a.n[2] - 2 : 0));
  const __m128i stride1 = _mm_set1_epi32(static_cast<std::int32_t>(a.stride[1]));
  const __m128i stride2 = _mm_set1_epi32(static_cast<std::int32_t>(a.stride[2]));
  const std::int64_t sx = a.n[0] > 1 ? a.stride[0] : 0, sy = a.n[1] > 1 ? a.stride[1] : 0,
                     sz = a.n[2] > 1 ? a.stride[2] : 0;
  std::int64_t i = begin;
  for (; i + 4 <= end; i += 4) {
    __m256d x = lane_coordinates(x0, dx, i), y = lane_coordinates(y0, dy, i), z = lane_coordinates(z0, dz, i);
    const __m256d inside = _mm256_and_pd(_mm256_and_pd(inside_axis(x, a.last[0]), inside_axis(y, a.last[1])),
                                         inside_axis(z, a.last[2]));
    const int mask = _mm256_movemask_pd(inside);
    if (mask == 0) {
      _mm_storeu_ps(out + i, _mm_set1_ps(s.background));
      continue;
    }
    x = _mm256_and_pd(x, inside), y = _mm256_and_pd(y, inside), z = _mm256_and_pd(z, inside);
    const __m128i ix = _mm_min_epi32(_mm256_cvttpd_epi32(x), top_x);
    const __m128i iy = _mm_min_epi32(_mm256_cvttpd_epi32(y), top_y);
    const __m128i iz = _mm_min_epi32(_mm256_cvttpd_epi32(z), top_z);
    const __m256d fx = _mm256_sub_pd(x, _mm256_cvtepi32_pd(ix));
    const __m256d fy = _mm256_sub_pd(y, _mm256_cvtepi32_pd(iy));
    const __m256d fz = _mm256_sub_pd(z, _mm256_cvtepi32_pd(iz));
    alignas(16) std::int32_t offset[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(offset),
                    _mm_add_epi32(ix, _mm_add_epi32(_mm_mullo_epi32(iy, stride1), _mm_mullo_epi32(iz, stride2))));
    // The eight corners of the four cells, corner-major.
    alignas(32) double corner[8][4];
    for (int lane = 0; lane < 4; ++lane) {
      const Voxel* p = s.data + offset[lane];
      corner[0][lane] = double(p[0]);
      corner[1][lane] = double(p[sx]);
      corner[2][lane] = double(p[sy]);
      corner[3][lane] = double(p[sy + sx]);
      corner[4][lane] = double(p[sz]);
      corner[5][lane] = double(p[sz + sx]);
      corner[6][lane] = double(p[sz + sy]);
      corner[7][lane] = double(p[sz + sy + sx]);
    }
    const __m256d c00 = lerp4(corner[0], corner[1], fx), c10 = lerp4(corner[2], corner[3], fx);
    const __m256d c01 = lerp4(corner[4], corner[5], fx), c11 = lerp4(corner[6], corner[7], fx);
    const __m256d c0 = lerp4(c00, c10, fy), c1 = lerp4(c01, c11, fy);
    __m128 value = _mm256_cvtpd_ps(lerp4(c0, c1, fz));
    if (mask != 0xF) value = _mm_blendv_ps(_mm_set1_ps(s.background), value, as_float_mask(inside));
    _mm_storeu_ps(out + i, value);
  }
  scalar_span(s, x0, y0, z0, dx, dy, dz, i, end, out);
}

/// The span with the fastest kernel the sampler, the grid and the CPU allow.
template <class Sampler>
[[gnu::always_inline]] inline void sample_span(const Sampler& sampler, double x0, double y0, double z0, double dx,
                                               double dy, double dz, std::int64_t begin, std::int64_t end, float* out) {
  if constexpr (std::is_same_v<Sampler, NearestSampler<typename Sampler::voxel_type>>) {
    if (use_avx2_span(sampler.axes)) return nearest_span_avx2(sampler, x0, y0, z0, dx, dy, dz, begin, end, out);
  } else if constexpr (std::is_same_v<Sampler, TrilinearSampler<typename Sampler::voxel_type>>) {
    if (use_avx2_span(sampler.axes)) return trilinear_span_avx2(sampler, x0, y0, z0, dx, dy, dz, begin, end, out);
  }
  scalar_span(sampler, x0, y0, z0, dx, dy, dz, begin, end, out);
}

}  // namespace warpslice::detail
