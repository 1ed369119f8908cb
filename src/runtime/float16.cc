// fp16 and bf16 conversions by bit manipulation (float16.h).
#include "mib/runtime/float16.h"

#include <array>
#include <bit>

namespace mib {
namespace {

// Drops the low `shift` bits of `value`, rounding to nearest with ties to even.
uint32_t shift_right_rounded(uint32_t value, uint32_t shift) {
  const uint32_t kept = value >> shift;
  const uint32_t rest = value & ((1u << shift) - 1u);
  const uint32_t half = 1u << (shift - 1u);
  return kept + ((rest > half || (rest == half && (kept & 1u) != 0u)) ? 1u : 0u);
}

}  // namespace

uint16_t float_to_fp16(float value) {
  const uint32_t x = std::bit_cast<uint32_t>(value);
  const uint32_t sign = (x >> 16) & 0x8000u;
  const uint32_t magnitude = x & 0x7FFFFFFFu;
  if (magnitude > 0x7F800000u) {
    // NaN: keep the top payload bits and set the quiet bit, so it cannot turn into an infinity.
    return static_cast<uint16_t>(sign | 0x7E00u | ((magnitude >> 13) & 0x3FFu));
  }
  // 65520 = 65504 + half an ulp rounds (to even) up to 2^16, which fp16 cannot hold.
  if (magnitude >= 0x477FF000u) return static_cast<uint16_t>(sign | 0x7C00u);
  if (magnitude >= 0x38800000u) {
    // Normal in fp16 (>= 2^-14): rebias the exponent from 127 to 15, round the mantissa to 10
    // bits; a carry out of the mantissa correctly bumps the exponent.
    return static_cast<uint16_t>(sign | shift_right_rounded(magnitude - 0x38000000u, 13));
  }
  // At most half the smallest subnormal (2^-25, a tie, goes to the even zero): a signed zero.
  if (magnitude <= 0x33000000u) return static_cast<uint16_t>(sign);
  // Subnormal in fp16: the value in units of 2^-24, from the float's 24-bit significand.
  const uint32_t exponent = magnitude >> 23;  // 102..112
  const uint32_t significand = (magnitude & 0x7FFFFFu) | 0x800000u;
  return static_cast<uint16_t>(sign | shift_right_rounded(significand, 126u - exponent));
}

const float* fp16_table() {
  static const std::array<float, 65536> table = [] {
    std::array<float, 65536> t{};
    for (uint32_t bits = 0; bits < 65536u; ++bits)
      t[bits] = fp16_to_float(static_cast<uint16_t>(bits));
    return t;
  }();
  return table.data();
}

uint16_t float_to_bf16(float value) {
  const uint32_t x = std::bit_cast<uint32_t>(value);
  if ((x & 0x7FFFFFFFu) > 0x7F800000u) return static_cast<uint16_t>((x >> 16) | 0x0040u);
  // Rounding the low half away may carry into the exponent: the largest floats become infinity.
  return static_cast<uint16_t>(shift_right_rounded(x, 16) & 0xFFFFu);
}

}  // namespace mib
