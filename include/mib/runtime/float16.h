// 16-bit floating-point formats for storing (and streaming) network weights.
//
// IEEE 754 binary16 ("fp16": 1 sign, 5 exponent, 10 mantissa bits; largest finite 65504, smallest
// subnormal 2^-24) and bfloat16 ("bf16": the upper half of a float32, 8 exponent and 7 mantissa
// bits). Narrowing rounds to nearest, ties to even, in integer arithmetic (independent of the
// floating-point environment): values beyond the largest finite number become infinities, tiny
// values become subnormals or signed zeros, NaN stays a (quiet) NaN. Widening is exact.
#ifndef MIB_RUNTIME_FLOAT16_H_
#define MIB_RUNTIME_FLOAT16_H_

#include <bit>
#include <cstdint>

namespace mib {

uint16_t float_to_fp16(float value);
uint16_t float_to_bf16(float value);

// Inline: the portable matrix-vector kernels widen every weight they read.
inline float fp16_to_float(uint16_t bits) {
  const uint32_t sign = static_cast<uint32_t>(bits & 0x8000u) << 16;
  const uint32_t exponent = (bits >> 10) & 0x1Fu;
  uint32_t mantissa = bits & 0x3FFu;
  if (exponent == 0x1Fu) return std::bit_cast<float>(sign | 0x7F800000u | (mantissa << 13));
  if (exponent != 0) {
    return std::bit_cast<float>(sign | ((exponent + 112u) << 23) | (mantissa << 13));
  }
  if (mantissa == 0) return std::bit_cast<float>(sign);
  // Subnormal: normalise so that the leading one becomes the implicit bit.
  uint32_t float_exponent = 113;
  while ((mantissa & 0x400u) == 0) {
    mantissa <<= 1;
    --float_exponent;
  }
  return std::bit_cast<float>(sign | (float_exponent << 23) | ((mantissa & 0x3FFu) << 13));
}

// fp16_to_float() of every 16-bit pattern (65536 floats, 256 KB), built on the first call
// (thread-safe): the portable kernels widen through it, which is faster than the bit
// manipulation's branches.
const float* fp16_table();

inline float bf16_to_float(uint16_t bits) {
  return std::bit_cast<float>(static_cast<uint32_t>(bits) << 16);
}

}  // namespace mib

#endif  // MIB_RUNTIME_FLOAT16_H_
