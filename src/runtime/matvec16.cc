// The 16-bit matrix-vector kernels (matvec16.h).
#include "matvec16.h"

#include "mib/runtime/float16.h"

#if defined(__x86_64__)
#include <cpuid.h>
#include <immintrin.h>
#define MIB_HAVE_X86_KERNELS 1
#endif

namespace mib {
namespace {

const float* g_fp16_table = nullptr;  // set by portable_matvec16() before any kernel runs

inline float fp16_from_table(uint16_t bits) { return g_fp16_table[bits]; }

// Each row keeps eight partial sums, so that the additions do not form one long dependency chain
// and the compiler can map them onto vector lanes.
template <float (*kWiden)(uint16_t)>
void portable_kernel(const uint16_t* w, int rows, int cols, const float* x, float alpha, float* y) {
  constexpr int kLanes = 8;
  for (int r = 0; r < rows; ++r) {
    const uint16_t* row = w + static_cast<long>(r) * cols;
    float sum[kLanes] = {};
    int c = 0;
    for (; c + kLanes <= cols; c += kLanes) {
      for (int k = 0; k < kLanes; ++k) sum[k] += kWiden(row[c + k]) * x[c + k];
    }
    for (; c < cols; ++c) sum[0] += kWiden(row[c]) * x[c];
    float total = 0.0f;
    for (float s : sum) total += s;
    y[r] += alpha * total;
  }
}

#if defined(MIB_HAVE_X86_KERNELS)

#define MIB_AVX2 __attribute__((target("avx2,fma,f16c")))

MIB_AVX2 inline __m256 widen_fp16x8(const uint16_t* p) {
  return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

MIB_AVX2 inline __m256 widen_bf16x8(const uint16_t* p) {
  const __m256i wide = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  return _mm256_castsi256_ps(_mm256_slli_epi32(wide, 16));
}

MIB_AVX2 inline float horizontal_sum(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_movehdup_ps(s));
  return _mm_cvtss_f32(s);
}

// Four rows per step, 16 columns per step with two accumulators per row (eight FMA chains in
// flight, enough to keep up with memory).
template <__m256 (*kWiden8)(const uint16_t*), float (*kWiden)(uint16_t)>
MIB_AVX2 void avx2_kernel(const uint16_t* w, int rows, int cols, const float* x, float alpha,
                          float* y) {
  int r = 0;
  for (; r + 4 <= rows; r += 4) {
    const uint16_t* row[4];
    for (int k = 0; k < 4; ++k) row[k] = w + static_cast<long>(r + k) * cols;
    __m256 a[4], b[4];
    for (int k = 0; k < 4; ++k) a[k] = b[k] = _mm256_setzero_ps();
    int c = 0;
    for (; c + 16 <= cols; c += 16) {
      const __m256 x0 = _mm256_loadu_ps(x + c);
      const __m256 x1 = _mm256_loadu_ps(x + c + 8);
      for (int k = 0; k < 4; ++k) {
        a[k] = _mm256_fmadd_ps(kWiden8(row[k] + c), x0, a[k]);
        b[k] = _mm256_fmadd_ps(kWiden8(row[k] + c + 8), x1, b[k]);
      }
    }
    for (; c + 8 <= cols; c += 8) {
      const __m256 x0 = _mm256_loadu_ps(x + c);
      for (int k = 0; k < 4; ++k) a[k] = _mm256_fmadd_ps(kWiden8(row[k] + c), x0, a[k]);
    }
    for (int k = 0; k < 4; ++k) {
      float sum = horizontal_sum(_mm256_add_ps(a[k], b[k]));
      for (int t = c; t < cols; ++t) sum += kWiden(row[k][t]) * x[t];
      y[r + k] += alpha * sum;
    }
  }
  for (; r < rows; ++r) {
    const uint16_t* one = w + static_cast<long>(r) * cols;
    __m256 a = _mm256_setzero_ps();
    int c = 0;
    for (; c + 8 <= cols; c += 8) a = _mm256_fmadd_ps(kWiden8(one + c), _mm256_loadu_ps(x + c), a);
    float sum = horizontal_sum(a);
    for (; c < cols; ++c) sum += kWiden(one[c]) * x[c];
    y[r] += alpha * sum;
  }
}

#endif  // MIB_HAVE_X86_KERNELS

}  // namespace

bool cpu_has_avx2_fma_f16c() {
#if defined(MIB_HAVE_X86_KERNELS)
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return false;
  // F16C is CPUID leaf 1, ECX bit 29 (not every compiler's __builtin_cpu_supports knows it); the
  // AVX2 check above already covers the operating system's saving of the YMM registers.
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (__get_cpuid(1, &eax, &ebx, &ecx, &edx) == 0) return false;
  return (ecx & (1u << 29)) != 0;
#else
  return false;
#endif
}

Matvec16Kernel portable_matvec16(WeightPrecision precision) {
  if (precision == WeightPrecision::kBFloat16) return portable_kernel<bf16_to_float>;
  g_fp16_table = fp16_table();
  return portable_kernel<fp16_from_table>;
}

Matvec16Kernel avx2_matvec16(WeightPrecision precision) {
#if defined(MIB_HAVE_X86_KERNELS)
  static const bool supported = cpu_has_avx2_fma_f16c();
  if (!supported) return nullptr;
  return precision == WeightPrecision::kFloat16 ? avx2_kernel<widen_fp16x8, fp16_to_float>
                                                : avx2_kernel<widen_bf16x8, bf16_to_float>;
#else
  (void)precision;
  return nullptr;
#endif
}

}  // namespace mib
