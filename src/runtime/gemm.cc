// The batch kernels (gemm.h).
#include "gemm.h"

#include <Eigen/Core>
#include <algorithm>

#include "matvec16.h"
#include "matvec8.h"
#include "mib/runtime/float16.h"

#if defined(__x86_64__)
#include <cpuid.h>
#include <immintrin.h>
#define MIB_HAVE_X86_KERNELS 1
#endif

namespace mib {
namespace {

inline float widen_float(float v) { return v; }

const float* g_fp16_table = nullptr;  // set by portable_gemm() before any kernel runs

inline float fp16_from_table(uint16_t bits) { return g_fp16_table[bits]; }

// `rows` rows of W from row `first` as floats: the weights themselves for float32, otherwise
// widened into `scratch`.
template <typename T, float (*kWiden)(T)>
const float* portable_tile(const void* w, int first, int rows, int cols, float* scratch) {
  const T* src = static_cast<const T*>(w) + static_cast<long>(first) * cols;
  if constexpr (sizeof(T) == sizeof(float)) {
    return reinterpret_cast<const float*>(src);
  } else {
    const long count = static_cast<long>(rows) * cols;
    for (long i = 0; i < count; ++i) scratch[i] = kWiden(src[i]);
    return scratch;
  }
}

// Y = tile X as Eigen's coefficient-wise (lazy) product: vectorised dot products along the
// contiguous inner dimension and, unlike its blocked product, no workspace to allocate.
void portable_rows(const float* tile, int rows, int cols, const float* x, int ldx, int n, float* y,
                   int ldy) {
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMajor> w(tile, rows, cols);
  const Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>> in(x, cols, n,
                                                                      Eigen::OuterStride<>(ldx));
  Eigen::Map<Eigen::MatrixXf, 0, Eigen::OuterStride<>> out(y, rows, n, Eigen::OuterStride<>(ldy));
  out.noalias() = w.lazyProduct(in);
}

template <typename T, float (*kWiden)(T)>
void portable_kernel(const void* w, int rows, int cols, const float* x, int ldx, int n, float* y,
                     int ldy, float* scratch) {
  int r = 0;
  for (; r + kGemmTileRows <= rows; r += kGemmTileRows) {
    const float* tile = portable_tile<T, kWiden>(w, r, kGemmTileRows, cols, scratch);
    portable_rows(tile, kGemmTileRows, cols, x, ldx, n, y + r, ldy);
  }
  for (; r < rows; ++r) {
    const float* tile = portable_tile<T, kWiden>(w, r, 1, cols, scratch);
    portable_rows(tile, 1, cols, x, ldx, n, y + r, ldy);
  }
}

// One int8 output: the row's scale times the exact integer dot product.
inline float int8_output(float scale, int32_t sum) {
  return static_cast<float>(static_cast<double>(scale) * static_cast<double>(sum));
}

void portable_kernel8(const int8_t* w, const float* scales, int rows, int cols, const int16_t* x,
                      int ldx, int n, float* y, int ldy, int16_t* /*scratch*/) {
  for (int r = 0; r < rows; ++r) {
    const int8_t* row = w + static_cast<long>(r) * cols;
    for (int j = 0; j < n; ++j) {
      const int16_t* column = x + static_cast<long>(j) * ldx;
      int32_t sum = 0;
      for (int c = 0; c < cols; ++c) sum += static_cast<int32_t>(row[c]) * column[c];
      y[static_cast<long>(j) * ldy + r] = int8_output(scales[r], sum);
    }
  }
}

#if defined(MIB_HAVE_X86_KERNELS)

#define MIB_AVX2 __attribute__((target("avx2,fma,f16c")))

MIB_AVX2 inline float horizontal_sum(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_movehdup_ps(s));
  return _mm_cvtss_f32(s);
}

MIB_AVX2 void widen_fp16(const uint16_t* src, long count, float* dst) {
  long i = 0;
  for (; i + 8 <= count; i += 8) {
    _mm256_storeu_ps(dst + i,
                     _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i))));
  }
  for (; i < count; ++i) dst[i] = fp16_to_float(src[i]);
}

MIB_AVX2 void widen_bf16(const uint16_t* src, long count, float* dst) {
  long i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256i wide =
        _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i)));
    _mm256_storeu_ps(dst + i, _mm256_castsi256_ps(_mm256_slli_epi32(wide, 16)));
  }
  for (; i < count; ++i) dst[i] = bf16_to_float(src[i]);
}

// R rows x C columns of dot products, eight lanes each: R * C accumulators, C column vectors and
// one weight vector in the sixteen YMM registers for R = 4, C = 3.
template <int R, int C>
MIB_AVX2 inline void avx2_block(const float* w, int cols, const float* x, int ldx, float* y,
                                int ldy) {
  __m256 acc[R][C];
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) acc[i][j] = _mm256_setzero_ps();
  }
  int k = 0;
  for (; k + 8 <= cols; k += 8) {
    __m256 xv[C];
    for (int j = 0; j < C; ++j) xv[j] = _mm256_loadu_ps(x + static_cast<long>(j) * ldx + k);
    for (int i = 0; i < R; ++i) {
      const __m256 wv = _mm256_loadu_ps(w + static_cast<long>(i) * cols + k);
      for (int j = 0; j < C; ++j) acc[i][j] = _mm256_fmadd_ps(wv, xv[j], acc[i][j]);
    }
  }
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      float total = horizontal_sum(acc[i][j]);
      for (int t = k; t < cols; ++t) {
        total += w[static_cast<long>(i) * cols + t] * x[static_cast<long>(j) * ldx + t];
      }
      y[static_cast<long>(j) * ldy + i] = total;
    }
  }
}

template <int R>
MIB_AVX2 void avx2_rows(const float* tile, int cols, const float* x, int ldx, int n, float* y,
                        int ldy) {
  constexpr int kColumns = 3;
  int j = 0;
  for (; j + kColumns <= n; j += kColumns) {
    avx2_block<R, kColumns>(tile, cols, x + static_cast<long>(j) * ldx, ldx,
                            y + static_cast<long>(j) * ldy, ldy);
  }
  if (n - j == 2) {
    avx2_block<R, 2>(tile, cols, x + static_cast<long>(j) * ldx, ldx,
                     y + static_cast<long>(j) * ldy, ldy);
  } else if (n - j == 1) {
    avx2_block<R, 1>(tile, cols, x + static_cast<long>(j) * ldx, ldx,
                     y + static_cast<long>(j) * ldy, ldy);
  }
}

enum class Widen { kNone, kFp16, kBf16 };

template <Widen kWiden>
MIB_AVX2 const float* avx2_tile(const void* w, int first, int rows, int cols, float* scratch) {
  const long offset = static_cast<long>(first) * cols;
  const long count = static_cast<long>(rows) * cols;
  if constexpr (kWiden == Widen::kNone) {
    return static_cast<const float*>(w) + offset;
  } else if constexpr (kWiden == Widen::kFp16) {
    widen_fp16(static_cast<const uint16_t*>(w) + offset, count, scratch);
    return scratch;
  } else {
    widen_bf16(static_cast<const uint16_t*>(w) + offset, count, scratch);
    return scratch;
  }
}

template <Widen kWiden>
MIB_AVX2 void avx2_kernel(const void* w, int rows, int cols, const float* x, int ldx, int n,
                          float* y, int ldy, float* scratch) {
  int r = 0;
  for (; r + kGemmTileRows <= rows; r += kGemmTileRows) {
    const float* tile = avx2_tile<kWiden>(w, r, kGemmTileRows, cols, scratch);
    avx2_rows<kGemmTileRows>(tile, cols, x, ldx, n, y + r, ldy);
  }
  for (; r < rows; ++r) {
    const float* tile = avx2_tile<kWiden>(w, r, 1, cols, scratch);
    avx2_rows<1>(tile, cols, x, ldx, n, y + r, ldy);
  }
}

// ---- int8: tiles of 16-bit codes times 16-bit activations, multiply-added in pairs into int32.

MIB_AVX2 inline int32_t horizontal_sum_i32(__m256i v) {
  __m128i s = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4e));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xb1));
  return _mm_cvtsi128_si32(s);
}

// `rows` rows of codes from row `first`, each widened to `stride` 16-bit values (a multiple of
// 16; past cols they come from the next row or the padding and meet zero activations).
MIB_AVX2 void avx2_tile8(const int8_t* w, int first, int rows, int cols, int stride,
                         int16_t* tile) {
  for (int i = 0; i < rows; ++i) {
    const int8_t* row = w + static_cast<long>(first + i) * cols;
    int16_t* out = tile + static_cast<long>(i) * stride;
    for (int c = 0; c < stride; c += 16) {
      _mm256_storeu_si256(
          reinterpret_cast<__m256i*>(out + c),
          _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row + c))));
    }
  }
}

// R rows x C columns of int8 dot products over `steps` groups of 16 values.
template <int R, int C>
MIB_AVX2 inline void avx2_block8(const int16_t* tile, int stride, int steps, const float* scales,
                                 const int16_t* x, int ldx, float* y, int ldy) {
  __m256i acc[R][C];
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) acc[i][j] = _mm256_setzero_si256();
  }
  for (int s = 0; s < steps; ++s) {
    __m256i xv[C];
    for (int j = 0; j < C; ++j) {
      xv[j] = _mm256_loadu_si256(
          reinterpret_cast<const __m256i*>(x + static_cast<long>(j) * ldx + 16 * s));
    }
    for (int i = 0; i < R; ++i) {
      const __m256i wv = _mm256_loadu_si256(
          reinterpret_cast<const __m256i*>(tile + static_cast<long>(i) * stride + 16 * s));
      for (int j = 0; j < C; ++j)
        acc[i][j] = _mm256_add_epi32(acc[i][j], _mm256_madd_epi16(wv, xv[j]));
    }
  }
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      y[static_cast<long>(j) * ldy + i] = int8_output(scales[i], horizontal_sum_i32(acc[i][j]));
    }
  }
}

template <int R>
MIB_AVX2 void avx2_rows8(const int16_t* tile, int stride, int steps, const float* scales,
                         const int16_t* x, int ldx, int n, float* y, int ldy) {
  constexpr int kColumns = 3;
  int j = 0;
  for (; j + kColumns <= n; j += kColumns) {
    avx2_block8<R, kColumns>(tile, stride, steps, scales, x + static_cast<long>(j) * ldx, ldx,
                             y + static_cast<long>(j) * ldy, ldy);
  }
  const int16_t* xj = x + static_cast<long>(j) * ldx;
  float* yj = y + static_cast<long>(j) * ldy;
  if (n - j == 2) {
    avx2_block8<R, 2>(tile, stride, steps, scales, xj, ldx, yj, ldy);
  } else if (n - j == 1) {
    avx2_block8<R, 1>(tile, stride, steps, scales, xj, ldx, yj, ldy);
  }
}

MIB_AVX2 void avx2_kernel8(const int8_t* w, const float* scales, int rows, int cols,
                           const int16_t* x, int ldx, int n, float* y, int ldy, int16_t* scratch) {
  const int stride = int8_activation_size(cols);
  const int steps = (cols + 15) / 16;
  int r = 0;
  for (; r + kGemmTileRows <= rows; r += kGemmTileRows) {
    avx2_tile8(w, r, kGemmTileRows, cols, stride, scratch);
    avx2_rows8<kGemmTileRows>(scratch, stride, steps, scales + r, x, ldx, n, y + r, ldy);
  }
  for (; r < rows; ++r) {
    avx2_tile8(w, r, 1, cols, stride, scratch);
    avx2_rows8<1>(scratch, stride, steps, scales + r, x, ldx, n, y + r, ldy);
  }
}

#define MIB_AVX512_VNNI __attribute__((target("avx512f,avx512bw,avx512vnni,avx2")))

// Through memory: GCC 12's _mm512_extracti64x4_epi64 trips its own -Wuninitialized.
MIB_AVX512_VNNI inline int32_t horizontal_sum16_i32(__m512i v) {
  alignas(64) int32_t lanes[16];
  _mm512_store_si512(static_cast<void*>(lanes), v);
  return horizontal_sum_i32(
      _mm256_add_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(lanes)),
                       _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes + 8))));
}

// As avx2_block8 with 32 values per vector and VNNI's fused multiply-add of pairs (vpdpwssd).
template <int R, int C>
MIB_AVX512_VNNI inline void avx512_block8(const int16_t* tile, int stride, int steps,
                                          const float* scales, const int16_t* x, int ldx, float* y,
                                          int ldy) {
  __m512i acc[R][C];
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) acc[i][j] = _mm512_setzero_si512();
  }
  for (int s = 0; s < steps; ++s) {
    __m512i xv[C];
    for (int j = 0; j < C; ++j) {
      xv[j] = _mm512_loadu_si512(static_cast<const void*>(x + static_cast<long>(j) * ldx + 32 * s));
    }
    for (int i = 0; i < R; ++i) {
      const __m512i wv = _mm512_loadu_si512(
          static_cast<const void*>(tile + static_cast<long>(i) * stride + 32 * s));
      for (int j = 0; j < C; ++j) acc[i][j] = _mm512_dpwssd_epi32(acc[i][j], wv, xv[j]);
    }
  }
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) {
      y[static_cast<long>(j) * ldy + i] = int8_output(scales[i], horizontal_sum16_i32(acc[i][j]));
    }
  }
}

template <int R>
MIB_AVX512_VNNI void avx512_rows8(const int16_t* tile, int stride, int steps, const float* scales,
                                  const int16_t* x, int ldx, int n, float* y, int ldy) {
  constexpr int kColumns = 4;
  int j = 0;
  for (; j + kColumns <= n; j += kColumns) {
    avx512_block8<R, kColumns>(tile, stride, steps, scales, x + static_cast<long>(j) * ldx, ldx,
                               y + static_cast<long>(j) * ldy, ldy);
  }
  const int16_t* xj = x + static_cast<long>(j) * ldx;
  float* yj = y + static_cast<long>(j) * ldy;
  if (n - j == 3) {
    avx512_block8<R, 3>(tile, stride, steps, scales, xj, ldx, yj, ldy);
  } else if (n - j == 2) {
    avx512_block8<R, 2>(tile, stride, steps, scales, xj, ldx, yj, ldy);
  } else if (n - j == 1) {
    avx512_block8<R, 1>(tile, stride, steps, scales, xj, ldx, yj, ldy);
  }
}

MIB_AVX512_VNNI void avx512_kernel8(const int8_t* w, const float* scales, int rows, int cols,
                                    const int16_t* x, int ldx, int n, float* y, int ldy,
                                    int16_t* scratch) {
  const int stride = int8_activation_size(cols);
  const int steps = (cols + 31) / 32;
  int r = 0;
  for (; r + kGemmTileRows <= rows; r += kGemmTileRows) {
    avx2_tile8(w, r, kGemmTileRows, cols, stride, scratch);
    avx512_rows8<kGemmTileRows>(scratch, stride, steps, scales + r, x, ldx, n, y + r, ldy);
  }
  for (; r < rows; ++r) {
    avx2_tile8(w, r, 1, cols, stride, scratch);
    avx512_rows8<1>(scratch, stride, steps, scales + r, x, ldx, n, y + r, ldy);
  }
}

#define MIB_AVX512 __attribute__((target("avx512f,avx2,fma,f16c")))

// Through memory: GCC 12's _mm512_reduce_add_ps trips its own -Wuninitialized.
MIB_AVX512 inline float horizontal_sum16(__m512 v) {
  alignas(64) float lanes[16];
  _mm512_store_ps(lanes, v);
  return horizontal_sum(_mm256_add_ps(_mm256_load_ps(lanes), _mm256_load_ps(lanes + 8)));
}

// As avx2_block, sixteen lanes; the last partial group of columns is read with a mask.
template <int R, int C>
MIB_AVX512 inline void avx512_block(const float* w, int cols, const float* x, int ldx, float* y,
                                    int ldy) {
  __m512 acc[R][C];
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) acc[i][j] = _mm512_setzero_ps();
  }
  int k = 0;
  for (; k + 16 <= cols; k += 16) {
    __m512 xv[C];
    for (int j = 0; j < C; ++j) xv[j] = _mm512_loadu_ps(x + static_cast<long>(j) * ldx + k);
    for (int i = 0; i < R; ++i) {
      const __m512 wv = _mm512_loadu_ps(w + static_cast<long>(i) * cols + k);
      for (int j = 0; j < C; ++j) acc[i][j] = _mm512_fmadd_ps(wv, xv[j], acc[i][j]);
    }
  }
  if (k < cols) {
    const __mmask16 mask = static_cast<__mmask16>((1u << (cols - k)) - 1u);
    __m512 xv[C];
    for (int j = 0; j < C; ++j) {
      xv[j] = _mm512_maskz_loadu_ps(mask, x + static_cast<long>(j) * ldx + k);
    }
    for (int i = 0; i < R; ++i) {
      const __m512 wv = _mm512_maskz_loadu_ps(mask, w + static_cast<long>(i) * cols + k);
      for (int j = 0; j < C; ++j) acc[i][j] = _mm512_fmadd_ps(wv, xv[j], acc[i][j]);
    }
  }
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) y[static_cast<long>(j) * ldy + i] = horizontal_sum16(acc[i][j]);
  }
}

template <int R>
MIB_AVX512 void avx512_rows(const float* tile, int cols, const float* x, int ldx, int n, float* y,
                            int ldy) {
  constexpr int kColumns = 4;
  int j = 0;
  for (; j + kColumns <= n; j += kColumns) {
    avx512_block<R, kColumns>(tile, cols, x + static_cast<long>(j) * ldx, ldx,
                              y + static_cast<long>(j) * ldy, ldy);
  }
  const float* xj = x + static_cast<long>(j) * ldx;
  float* yj = y + static_cast<long>(j) * ldy;
  if (n - j == 3) {
    avx512_block<R, 3>(tile, cols, xj, ldx, yj, ldy);
  } else if (n - j == 2) {
    avx512_block<R, 2>(tile, cols, xj, ldx, yj, ldy);
  } else if (n - j == 1) {
    avx512_block<R, 1>(tile, cols, xj, ldx, yj, ldy);
  }
}

template <Widen kWiden>
MIB_AVX512 void avx512_kernel(const void* w, int rows, int cols, const float* x, int ldx, int n,
                              float* y, int ldy, float* scratch) {
  int r = 0;
  for (; r + kGemmTileRows <= rows; r += kGemmTileRows) {
    const float* tile = avx2_tile<kWiden>(w, r, kGemmTileRows, cols, scratch);
    avx512_rows<kGemmTileRows>(tile, cols, x, ldx, n, y + r, ldy);
  }
  for (; r < rows; ++r) {
    const float* tile = avx2_tile<kWiden>(w, r, 1, cols, scratch);
    avx512_rows<1>(tile, cols, x, ldx, n, y + r, ldy);
  }
}

bool cpu_has_avx512f() {
  __builtin_cpu_init();
  return cpu_has_avx2_fma_f16c() && __builtin_cpu_supports("avx512f") != 0;
}

#endif  // MIB_HAVE_X86_KERNELS

}  // namespace

Gemm8Kernel portable_gemm8() { return portable_kernel8; }

GemmKernel portable_gemm(WeightPrecision precision) {
  switch (precision) {
    case WeightPrecision::kFloat32:
      return portable_kernel<float, widen_float>;
    case WeightPrecision::kFloat16:
      g_fp16_table = fp16_table();
      return portable_kernel<uint16_t, fp16_from_table>;
    case WeightPrecision::kBFloat16:
      return portable_kernel<uint16_t, bf16_to_float>;
    case WeightPrecision::kInt8:
      break;  // portable_gemm8()
  }
  return nullptr;
}

}  // namespace mib

namespace mib {
namespace {

GemmKernel for_precision(WeightPrecision precision, GemmKernel f32, GemmKernel fp16,
                         GemmKernel bf16) {
  return precision == WeightPrecision::kFloat32   ? f32
         : precision == WeightPrecision::kFloat16 ? fp16
                                                  : bf16;
}

}  // namespace

GemmKernel avx2_gemm(WeightPrecision precision) {
#if defined(MIB_HAVE_X86_KERNELS)
  static const bool supported = cpu_has_avx2_fma_f16c();
  if (!supported) return nullptr;
  return for_precision(precision, avx2_kernel<Widen::kNone>, avx2_kernel<Widen::kFp16>,
                       avx2_kernel<Widen::kBf16>);
#else
  (void)precision;
  return nullptr;
#endif
}

GemmKernel avx512_gemm(WeightPrecision precision) {
#if defined(MIB_HAVE_X86_KERNELS)
  static const bool supported = cpu_has_avx512f();
  if (!supported) return nullptr;
  return for_precision(precision, avx512_kernel<Widen::kNone>, avx512_kernel<Widen::kFp16>,
                       avx512_kernel<Widen::kBf16>);
#else
  (void)precision;
  return nullptr;
#endif
}

Gemm8Kernel avx2_gemm8() {
#if defined(MIB_HAVE_X86_KERNELS)
  static const bool supported = cpu_has_avx2_fma_f16c();
  return supported ? avx2_kernel8 : nullptr;
#else
  return nullptr;
#endif
}

Gemm8Kernel avx512_gemm8() {
#if defined(MIB_HAVE_X86_KERNELS)
  static const bool supported = cpu_has_avx512_vnni();
  return supported ? avx512_kernel8 : nullptr;
#else
  return nullptr;
#endif
}

}  // namespace mib
