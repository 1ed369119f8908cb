// Private: matrix-vector products from int8 weights for MoeNetwork, and the 16-bit activations
// they multiply (shared with the int8 batch kernels of gemm.h).
//
// An int8 layer input x is rounded to integers a = round(x / s) with one scale s per vector
// (|a| <= int8_activation_limit(cols), so that no sum of cols products of a code and an
// activation leaves int32), and each kernel computes
//     y[r] += alpha * scales[r] * sum_c W[r][c] * a[c]
// for a row-major rows x cols matrix of codes W, the sum in exact integer arithmetic and the
// product with the scales in the same float operations for every kernel: the portable, AVX2 and
// AVX-512 kernels give the same bits. The caller folds s into alpha. The SIMD kernels read each row
// in whole vectors (16 or 32 codes), past its end into the next row or the padding after the last
// (kInt8CodePadding): `x` must hold int8_activation_size(cols) values, zero from cols on.
#ifndef MIB_SRC_RUNTIME_MATVEC8_H_
#define MIB_SRC_RUNTIME_MATVEC8_H_

#include <cstdint>

namespace mib {

using Matvec8Kernel = void (*)(const int8_t* w, const float* scales, int rows, int cols,
                               const int16_t* x, float alpha, float* y);

// The largest activation magnitude for a layer of `cols` inputs: 32767 (16 bits) while
// 127 * cols * 32767 fits an int32 (cols <= 516), less above (25855 for 654 inputs).
int int8_activation_limit(int cols);
// The length of an activation buffer for `cols` inputs: cols rounded up to a multiple of 64.
int int8_activation_size(int cols);

// a[i] = round(x[i] / s) for i < n and s = max |x| / limit (0 when x is all zero; non-finite
// inputs give non-finite outputs, never undefined behaviour), and a[i] = 0 for n <= i <
// int8_activation_size(n); returns s.
float quantize_activations(const float* x, int n, int limit, int16_t* a);

Matvec8Kernel portable_matvec8();
// Null when the build is not for x86-64 or the processor lacks AVX2.
Matvec8Kernel avx2_matvec8();
// Null when the build is not for x86-64 or the processor lacks AVX-512F, BW or VNNI (vpdpwssd:
// the multiply-add of pairs and the add in one instruction).
Matvec8Kernel avx512_matvec8();

// Whether the processor has AVX2 and AVX-512F, BW and VNNI (false off x86-64); also used by
// gemm.cc.
bool cpu_has_avx512_vnni();

// y += alpha * scale * sum, in the one order every int8 kernel uses.
inline void int8_accumulate(float alpha, float scale, int32_t sum, float* y) {
  *y += static_cast<float>(static_cast<double>(alpha * scale) * static_cast<double>(sum));
}

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_MATVEC8_H_
