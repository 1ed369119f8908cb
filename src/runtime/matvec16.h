// Private: matrix-vector products from 16-bit weights for MoeNetwork.
//
// Each kernel computes y[r] += alpha * sum_c W[r][c] * x[c] for a row-major rows x cols matrix of
// fp16 or bf16 weights, widening them exactly to float and summing in float. The AVX2 kernels
// (compiled with a target attribute, so the project needs no -march flag) and the portable ones
// differ only in the order of the additions (and FMA's single rounding).
#ifndef MIB_SRC_RUNTIME_MATVEC16_H_
#define MIB_SRC_RUNTIME_MATVEC16_H_

#include <cstdint>

#include "mib/runtime/model.h"

namespace mib {

using Matvec16Kernel = void (*)(const uint16_t* w, int rows, int cols, const float* x, float alpha,
                                float* y);

// For kFloat16 or kBFloat16.
Matvec16Kernel portable_matvec16(WeightPrecision precision);
// Null when the build is not for x86-64 or the processor lacks AVX2, FMA or F16C.
Matvec16Kernel avx2_matvec16(WeightPrecision precision);

// Whether the processor has AVX2, FMA and F16C (false off x86-64); also used by gemm.cc.
bool cpu_has_avx2_fma_f16c();

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_MATVEC16_H_
