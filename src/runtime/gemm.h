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

GemmKernel portable_gemm(WeightPrecision precision);
// Null when the build is not for x86-64 or the processor lacks AVX2, FMA or F16C.
GemmKernel avx2_gemm(WeightPrecision precision);
// Null when the build is not for x86-64 or the processor lacks AVX-512F (or AVX2, FMA, F16C).
GemmKernel avx512_gemm(WeightPrecision precision);

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_GEMM_H_
