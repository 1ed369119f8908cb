// Private: matrix-matrix products for MoeBatchNetwork, from row-major weights in float32, fp16 or
// bf16 (the copies of moe_common.h).
//
// Each kernel computes Y[:, j] = W X[:, j] for the n columns of X (column-major, leading
// dimension ldx) into Y (column-major, leading dimension ldy), W being a row-major rows x cols
// matrix. It walks W in tiles of kGemmTileRows rows: a 16-bit tile is widened into `scratch`
// (kGemmTileRows * cols floats) once and then used for every column, so each weight is read from
// memory once per call however many columns there are. Sums are in float; the AVX-512 and AVX2
// kernels (target attributes, chosen at run time) and the portable one differ only in the order of
// additions and FMA's single rounding.
#ifndef MIB_SRC_RUNTIME_GEMM_H_
#define MIB_SRC_RUNTIME_GEMM_H_

#include <cstdint>

#include "mib/runtime/model.h"

namespace mib {

inline constexpr int kGemmTileRows = 4;

using GemmKernel = void (*)(const void* w, int rows, int cols, const float* x, int ldx, int n,
                            float* y, int ldy, float* scratch);

// For kFloat32, kFloat16 or kBFloat16.
GemmKernel portable_gemm(WeightPrecision precision);
// Null when the build is not for x86-64 or the processor lacks AVX2, FMA or F16C.
GemmKernel avx2_gemm(WeightPrecision precision);
// Null when the build is not for x86-64 or the processor lacks AVX-512F (or AVX2, FMA, F16C).
GemmKernel avx512_gemm(WeightPrecision precision);

// int8: Y[r, j] = scales[r] * sum_c W[r][c] A[c, j] for int8 codes W (row-major rows x cols, read
// past a row's end in whole vectors as matvec8.h says) and 16-bit activations A (column-major,
// leading dimension ldx >= int8_activation_size(cols), zero from cols on, |A| <=
// int8_activation_limit(cols)): exact integer sums, so every kernel gives the same bits. The
// caller multiplies by each column's activation scale. It walks W in tiles of kGemmTileRows rows
// widened to 16 bits into `scratch` (kGemmTileRows * int8_activation_size(cols) values).
using Gemm8Kernel = void (*)(const int8_t* w, const float* scales, int rows, int cols,
                             const int16_t* x, int ldx, int n, float* y, int ldy, int16_t* scratch);

Gemm8Kernel portable_gemm8();
// Null when the build is not for x86-64 or the processor lacks AVX2.
Gemm8Kernel avx2_gemm8();
// Null when the build is not for x86-64 or the processor lacks AVX-512F, BW or VNNI.
Gemm8Kernel avx512_gemm8();

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_GEMM_H_
