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
/// Whether the CPU has AVX2 and set_span_kernel has not asked for the scalar kernels.
bool use_avx2();

// Four consecutive pixels' continuous indices along one axis: origin + (i + lane) * step.
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d lane_coordinates(double origin, double step,
                                                                            std::int64_t i) {
  const __m256d di = _mm256_add_pd(_mm256_set1_pd(static_cast<double>(i)), _mm256_set_pd(3.0, 2.0, 1.0, 0.0));
  return _mm256_add_pd(_mm256_set1_pd(origin), _mm256_mul_pd(di, _mm256_set1_pd(step)));
}

// The first `count` of four lanes (1 to 3: a span's ragged last block) as an all-ones mask.
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d first_lanes(std::int64_t count) {
  return _mm256_cmp_pd(_mm256_set_pd(3.0, 2.0, 1.0, 0.0), _mm256_set1_pd(static_cast<double>(count)), _CMP_LT_OQ);
}

// Lanes whose index lies in [0, last] (false for NaN), as the scalar GridAxes::inside.
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d inside_axis(__m256d c, double last) {
  return _mm256_and_pd(_mm256_cmp_pd(c, _mm256_setzero_pd(), _CMP_GE_OQ),
                       _mm256_cmp_pd(c, _mm256_set1_pd(last), _CMP_LE_OQ));
}

// lo + t * (hi - lo), lane by lane, as the scalar sampler blends.
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d lerp4(__m256d lo, __m256d hi, __m256d t) {
  return _mm256_add_pd(lo, _mm256_mul_pd(t, _mm256_sub_pd(hi, lo)));
}

// Voxel k past each of four lanes' lower corners, as four doubles.
template <class Voxel>
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d corner_lanes(const Voxel* p0, const Voxel* p1,
                                                                        const Voxel* p2, const Voxel* p3,
                                                                        std::int64_t k) {
  if constexpr (std::is_same_v<Voxel, float>)
    return _mm256_cvtps_pd(_mm_setr_ps(p0[k], p1[k], p2[k], p3[k]));
  else
    return _mm256_cvtepi32_pd(_mm_setr_epi32(p0[k], p1[k], p2[k], p3[k]));
}

// The lanes' inside mask as a float blend mask: a true lane is an all-ones double, a NaN with
// its sign bit set, which the conversion keeps; blendv reads only the sign.
[[gnu::target("avx2"), gnu::always_inline]] inline __m128 as_float_mask(__m256d inside) {
  return _mm256_cvtpd_ps(inside);
}

// The line a span samples: continuous index (x0, y0, z0) + i * (dx, dy, dz).
struct SpanLine {
  double x0, y0, z0, dx, dy, dz;
};

// Four pixels from i on: their indices, and which of them are inside the grid and in `valid`.
struct LaneBlock {
  __m256d x, y, z, inside;
  int mask;
};

[[gnu::target("avx2"), gnu::always_inline]] inline LaneBlock lane_block(const GridAxes& a, __m256d x, __m256d y,
                                                                        __m256d z, __m256d valid) {
  LaneBlock b;
  b.x = x, b.y = y, b.z = z;
  b.inside = _mm256_and_pd(_mm256_and_pd(inside_axis(b.x, a.last[0]), inside_axis(b.y, a.last[1])),
                           _mm256_and_pd(inside_axis(b.z, a.last[2]), valid));
  b.mask = _mm256_movemask_pd(b.inside);
  // Lanes outside read voxel 0 (a real one) and are replaced by the background.
  b.x = _mm256_and_pd(b.x, b.inside), b.y = _mm256_and_pd(b.y, b.inside), b.z = _mm256_and_pd(b.z, b.inside);
  return b;
}

[[gnu::target("avx2"), gnu::always_inline]] inline LaneBlock lane_block(const GridAxes& a, const SpanLine& line,
                                                                        std::int64_t i, __m256d valid) {
  return lane_block(a, lane_coordinates(line.x0, line.dx, i), lane_coordinates(line.y0, line.dy, i),
                    lane_coordinates(line.z0, line.dz, i), valid);
}

// A span's continuous indices into separate x, y and z rows, formed as the span kernels form
// them (origin + i * step in double, no fused multiply-add), four pixels a store.
[[gnu::target("avx2")]] inline void line_points_avx2(const SpanLine& line, std::int64_t begin, std::int64_t end,
                                                     double* __restrict x, double* __restrict y, double* __restrict z) {
  std::int64_t i = begin;
  for (; i + 4 <= end; i += 4) {
    _mm256_storeu_pd(x + i, lane_coordinates(line.x0, line.dx, i));
    _mm256_storeu_pd(y + i, lane_coordinates(line.y0, line.dy, i));
    _mm256_storeu_pd(z + i, lane_coordinates(line.z0, line.dz, i));
  }
  if (i == end) return;
  const __m256i valid = _mm256_castpd_si256(first_lanes(end - i));
  _mm256_maskstore_pd(x + i, valid, lane_coordinates(line.x0, line.dx, i));
  _mm256_maskstore_pd(y + i, valid, lane_coordinates(line.y0, line.dy, i));
  _mm256_maskstore_pd(z + i, valid, lane_coordinates(line.z0, line.dz, i));
}

/// `avx2`: use_avx2(), asked once per frame rather than once per span.
inline void line_points(bool avx2, const SpanLine& line, std::int64_t begin, std::int64_t end, double* __restrict x,
                        double* __restrict y, double* __restrict z) {
  if (avx2) return line_points_avx2(line, begin, end, x, y, z);
  for (std::int64_t i = begin; i < end; ++i) {
    const double di = static_cast<double>(i);
    x[i] = line.x0 + di * line.dx;
    y[i] = line.y0 + di * line.dy;
    z[i] = line.z0 + di * line.dz;
  }
}

// Four pixels' indices read from coordinate rows.
struct PointRows {
  const double *x, *y, *z;
};
[[gnu::target("avx2"), gnu::always_inline]] inline LaneBlock lane_block(const GridAxes& a, const PointRows& rows,
                                                                        std::int64_t i, __m256d valid) {
  const __m256d x = _mm256_maskload_pd(rows.x + i, _mm256_castpd_si256(valid));
  const __m256d y = _mm256_maskload_pd(rows.y + i, _mm256_castpd_si256(valid));
  const __m256d z = _mm256_maskload_pd(rows.z + i, _mm256_castpd_si256(valid));
  return lane_block(a, x, y, z, valid);
}

// Voxel offsets ix + iy * stride1 + iz * stride2 of four lanes (they fit 32 bits: use_avx2_span).
[[gnu::target("avx2"), gnu::always_inline]] inline void lane_offsets(const GridAxes& a, __m128i ix, __m128i iy,
                                                                     __m128i iz, std::int32_t offset[4]) {
  const __m128i stride1 = _mm_set1_epi32(static_cast<std::int32_t>(a.stride[1]));
  const __m128i stride2 = _mm_set1_epi32(static_cast<std::int32_t>(a.stride[2]));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(offset),
                   _mm_add_epi32(ix, _mm_add_epi32(_mm_mullo_epi32(iy, stride1), _mm_mullo_epi32(iz, stride2))));
}

template <class Voxel, class Source>
[[gnu::target("avx2"), gnu::always_inline]] inline __m128 sample_block(const NearestSampler<Voxel>& s,
                                                                       const Source& line, std::int64_t i,
                                                                       __m256d valid) {
  const LaneBlock b = lane_block(s.axes, line, i, valid);
  if (b.mask == 0) return _mm_set1_ps(s.background);
  const __m256d half = _mm256_set1_pd(0.5);
  alignas(16) std::int32_t offset[4];
  lane_offsets(s.axes, _mm256_cvttpd_epi32(_mm256_add_pd(b.x, half)), _mm256_cvttpd_epi32(_mm256_add_pd(b.y, half)),
               _mm256_cvttpd_epi32(_mm256_add_pd(b.z, half)), offset);
  const __m128 value = _mm_setr_ps(static_cast<float>(s.data[offset[0]]), static_cast<float>(s.data[offset[1]]),
                                   static_cast<float>(s.data[offset[2]]), static_cast<float>(s.data[offset[3]]));
  return b.mask == 0xF ? value : _mm_blendv_ps(_mm_set1_ps(s.background), value, as_float_mask(b.inside));
}

template <class Voxel, class Source>
[[gnu::target("avx2"), gnu::always_inline]] inline __m128 sample_block(const TrilinearSampler<Voxel>& s,
                                                                       const Source& line, std::int64_t i,
                                                                       __m256d valid) {
  const GridAxes& a = s.axes;
  const LaneBlock b = lane_block(a, line, i, valid);
  if (b.mask == 0) return _mm_set1_ps(s.background);
  // The lower corner's largest index per axis: n - 2, or 0 on an axis of one voxel (whose
  // neighbour step is then 0), as the scalar sampler clamps.
  const auto top = [&](int axis) { return static_cast<std::int32_t>(a.n[axis] > 1 ? a.n[axis] - 2 : 0); };
  const __m128i ix = _mm_min_epi32(_mm256_cvttpd_epi32(b.x), _mm_set1_epi32(top(0)));
  const __m128i iy = _mm_min_epi32(_mm256_cvttpd_epi32(b.y), _mm_set1_epi32(top(1)));
  const __m128i iz = _mm_min_epi32(_mm256_cvttpd_epi32(b.z), _mm_set1_epi32(top(2)));
  const __m256d fx = _mm256_sub_pd(b.x, _mm256_cvtepi32_pd(ix));
  const __m256d fy = _mm256_sub_pd(b.y, _mm256_cvtepi32_pd(iy));
  const __m256d fz = _mm256_sub_pd(b.z, _mm256_cvtepi32_pd(iz));
  alignas(16) std::int32_t offset[4];
  lane_offsets(a, ix, iy, iz, offset);
  const std::int64_t sx = a.n[0] > 1 ? a.stride[0] : 0, sy = a.n[1] > 1 ? a.stride[1] : 0,
                     sz = a.n[2] > 1 ? a.stride[2] : 0;
  // Corner k of the four cells as four doubles, built in registers: going through memory would
  // stall every wide load on four narrow stores. Voxel to int32 or float, then to double, is exact.
  const Voxel *p0 = s.data + offset[0], *p1 = s.data + offset[1], *p2 = s.data + offset[2], *p3 = s.data + offset[3];
  const __m256d c00 = lerp4(corner_lanes(p0, p1, p2, p3, 0), corner_lanes(p0, p1, p2, p3, sx), fx);
  const __m256d c10 = lerp4(corner_lanes(p0, p1, p2, p3, sy), corner_lanes(p0, p1, p2, p3, sy + sx), fx);
  const __m256d c01 = lerp4(corner_lanes(p0, p1, p2, p3, sz), corner_lanes(p0, p1, p2, p3, sz + sx), fx);
  const __m256d c11 = lerp4(corner_lanes(p0, p1, p2, p3, sz + sy), corner_lanes(p0, p1, p2, p3, sz + sy + sx), fx);
  const __m128 value = _mm256_cvtpd_ps(lerp4(lerp4(c00, c10, fy), lerp4(c01, c11, fy), fz));
  return b.mask == 0xF ? value : _mm_blendv_ps(_mm_set1_ps(s.background), value, as_float_mask(b.inside));
}

// Whole blocks of four, then the last one to three pixels as a block whose extra lanes are
// neither sampled nor stored (a masked store does not touch them): no scalar tail per span.
template <class Sampler, class Source>
[[gnu::target("avx2"), gnu::always_inline]] inline void blocks_avx2(const Sampler& s, const Source& line,
                                                                    std::int64_t begin, std::int64_t end, float* out) {
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  std::int64_t i = begin;
  for (; i + 4 <= end; i += 4) _mm_storeu_ps(out + i, sample_block(s, line, i, all));
  if (i == end) return;
  const __m256d valid = first_lanes(end - i);
  _mm_maskstore_ps(out + i, _mm_castps_si128(as_float_mask(valid)), sample_block(s, line, i, valid));
}

// Whether a sampler has AVX2 blocks (sample_block above): nearest and trilinear.
template <class Sampler>
inline constexpr bool kHasAvx2Blocks = std::is_same_v<Sampler, NearestSampler<typename Sampler::voxel_type>> ||
                                       std::is_same_v<Sampler, TrilinearSampler<typename Sampler::voxel_type>>;

template <class Sampler>
[[gnu::target("avx2")]] void span_avx2(const Sampler& s, const SpanLine& line, std::int64_t begin, std::int64_t end,
                                       float* out) {
  blocks_avx2(s, line, begin, end, out);
}

template <class Sampler>
[[gnu::target("avx2")]] void points_avx2(const Sampler& s, const PointRows& rows, std::int64_t begin, std::int64_t end,
                                         float* out) {
  blocks_avx2(s, rows, begin, end, out);
}

/// The span with the fastest kernel the sampler, the grid and the CPU allow.
template <class Sampler>
[[gnu::always_inline]] inline void sample_span(const Sampler& sampler, double x0, double y0, double z0, double dx,
                                               double dy, double dz, std::int64_t begin, std::int64_t end, float* out) {
  if constexpr (kHasAvx2Blocks<Sampler>) {
    if (use_avx2_span(sampler.axes)) return span_avx2(sampler, {x0, y0, z0, dx, dy, dz}, begin, end, out);
  }
  scalar_span(sampler, x0, y0, z0, dx, dy, dz, begin, end, out);
}

}  // namespace warpslice::detail

namespace warpslice::detail {

/// Samples pixels [begin, end) at the indices given per pixel (x[i], y[i], z[i]); a NaN index
/// samples the background. Bit-identical to the sampler called pixel by pixel.
template <class Sampler>
[[gnu::always_inline]] inline void sample_points(const Sampler& sampler, const double* x, const double* y,
                                                 const double* z, std::int64_t begin, std::int64_t end, float* out) {
  if constexpr (kHasAvx2Blocks<Sampler>) {
    if (use_avx2_span(sampler.axes)) return points_avx2(sampler, PointRows{x, y, z}, begin, end, out);
  }
  for (std::int64_t i = begin; i < end; ++i) out[i] = sampler(x[i], y[i], z[i]);
}

}  // namespace warpslice::detail
