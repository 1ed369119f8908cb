// The int8 matrix-vector kernels and the activation rounding (matvec8.h).
#include "matvec8.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__x86_64__)
#include <immintrin.h>
#define MIB_HAVE_X86_KERNELS 1
#endif

namespace mib {

int int8_activation_limit(int cols) {
  constexpr long kLargest = std::numeric_limits<int32_t>::max();
  const long per_unit = 127L * std::max(1, cols);
  return static_cast<int>(std::clamp(kLargest / per_unit, 1L, 32767L));
}

int int8_activation_size(int cols) { return (std::max(0, cols) + 63) / 64 * 64; }

float quantize_activations(const float* x, int n, int limit, int16_t* a) {
  std::fill(a + n, a + int8_activation_size(n), int16_t{0});
  float largest = 0.0f;
  for (int i = 0; i < n; ++i) {
    const float magnitude = std::fabs(x[i]);
    largest = magnitude > largest ? magnitude : largest;  // NaN is passed over
  }
  if (!(largest > 0.0f)) {
    std::fill(a, a + n, int16_t{0});
    return 0.0f;
  }
  const float bound = static_cast<float>(limit);
  const float inverse = bound / largest;
  for (int i = 0; i < n; ++i) {
    float v = x[i] * inverse;
    // Clamped first (NaN becomes the bound), so that the conversion is always defined.
    v = v < bound ? v : bound;
    v = v > -bound ? v : -bound;
    a[i] = static_cast<int16_t>(static_cast<int>(v + (v < 0.0f ? -0.5f : 0.5f)));
  }
  return largest / bound;
}

namespace {

void portable_kernel(const int8_t* w, const float* scales, int rows, int cols, const int16_t* x,
                     float alpha, float* y) {
  for (int r = 0; r < rows; ++r) {
    const int8_t* row = w + static_cast<long>(r) * cols;
    int32_t sum = 0;
    for (int c = 0; c < cols; ++c) sum += static_cast<int32_t>(row[c]) * x[c];
    int8_accumulate(alpha, scales[r], sum, y + r);
  }
}

#if defined(MIB_HAVE_X86_KERNELS)

#define MIB_AVX2 __attribute__((target("avx2")))

MIB_AVX2 inline int32_t horizontal_sum(__m256i v) {
  __m128i s = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4e));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xb1));
  return _mm_cvtsi128_si32(s);
}

// 16 codes sign-extended to 16 bits times 16 activations, summed in pairs into 8 int32 lanes.
MIB_AVX2 inline __m256i avx2_products(const int8_t* w, const int16_t* x) {
  const __m256i codes = _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(w)));
  return _mm256_madd_epi16(codes, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x)));
}

// One row at a time (one sequential stream of codes), 32 codes per step in two accumulators.
MIB_AVX2 void avx2_kernel(const int8_t* w, const float* scales, int rows, int cols,
                          const int16_t* x, float alpha, float* y) {
  const int steps = (cols + 15) / 16;
  for (int r = 0; r < rows; ++r) {
    const int8_t* row = w + static_cast<long>(r) * cols;
    __m256i a = _mm256_setzero_si256();
    __m256i b = _mm256_setzero_si256();
    int s = 0;
    for (; s + 2 <= steps; s += 2) {
      a = _mm256_add_epi32(a, avx2_products(row + 16 * s, x + 16 * s));
      b = _mm256_add_epi32(b, avx2_products(row + 16 * s + 16, x + 16 * s + 16));
    }
    if (s < steps) a = _mm256_add_epi32(a, avx2_products(row + 16 * s, x + 16 * s));
    int8_accumulate(alpha, scales[r], horizontal_sum(_mm256_add_epi32(a, b)), y + r);
  }
}

#define MIB_AVX512_VNNI __attribute__((target("avx512f,avx512bw,avx512vnni,avx2")))

// Through memory: GCC 12's _mm512_extracti64x4_epi64 trips its own -Wuninitialized.
MIB_AVX512_VNNI inline int32_t horizontal_sum16(__m512i v) {
  alignas(64) int32_t lanes[16];
  _mm512_store_si512(static_cast<void*>(lanes), v);
  return horizontal_sum(
      _mm256_add_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(lanes)),
                       _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes + 8))));
}

// acc + the products of 32 codes (sign-extended to 16 bits) and 32 activations, summed in pairs
// into 16 int32 lanes (vpdpwssd).
MIB_AVX512_VNNI inline __m512i avx512_products(__m512i acc, const int8_t* w, const int16_t* x) {
  const __m512i codes =
      _mm512_cvtepi8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(w)));
  return _mm512_dpwssd_epi32(acc, codes, _mm512_loadu_si512(static_cast<const void*>(x)));
}

// As avx2_kernel with 32 codes per vector.
MIB_AVX512_VNNI void avx512_kernel(const int8_t* w, const float* scales, int rows, int cols,
                                   const int16_t* x, float alpha, float* y) {
  const int steps = (cols + 31) / 32;
  for (int r = 0; r < rows; ++r) {
    const int8_t* row = w + static_cast<long>(r) * cols;
    __m512i a = _mm512_setzero_si512();
    __m512i b = _mm512_setzero_si512();
    int s = 0;
    for (; s + 2 <= steps; s += 2) {
      a = avx512_products(a, row + 32 * s, x + 32 * s);
      b = avx512_products(b, row + 32 * s + 32, x + 32 * s + 32);
    }
    if (s < steps) a = avx512_products(a, row + 32 * s, x + 32 * s);
    int8_accumulate(alpha, scales[r], horizontal_sum16(_mm512_add_epi32(a, b)), y + r);
  }
}

#endif  // MIB_HAVE_X86_KERNELS

}  // namespace

bool cpu_has_avx512_vnni() {
#if defined(MIB_HAVE_X86_KERNELS)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("avx512f") != 0 &&
         __builtin_cpu_supports("avx512bw") != 0 && __builtin_cpu_supports("avx512vnni") != 0;
#else
  return false;
#endif
}

Matvec8Kernel portable_matvec8() { return portable_kernel; }

Matvec8Kernel avx2_matvec8() {
#if defined(MIB_HAVE_X86_KERNELS)
  __builtin_cpu_init();
  static const bool supported = __builtin_cpu_supports("avx2") != 0;
  return supported ? avx2_kernel : nullptr;
#else
  return nullptr;
#endif
}

Matvec8Kernel avx512_matvec8() {
#if defined(MIB_HAVE_X86_KERNELS)
  static const bool supported = cpu_has_avx512_vnni();
  return supported ? avx512_kernel : nullptr;
#else
  return nullptr;
#endif
}

}  // namespace mib
