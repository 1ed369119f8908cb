// fp16 and bf16 conversions: special values, ties to even, and nearest rounding everywhere.
#include "mib/runtime/float16.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace mib {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

bool is_nan16(uint16_t h) { return (h & 0x7C00u) == 0x7C00u && (h & 0x3FFu) != 0; }

TEST(Fp16Test, KnownValues) {
  EXPECT_EQ(float_to_fp16(0.0f), 0x0000);
  EXPECT_EQ(float_to_fp16(-0.0f), 0x8000);
  EXPECT_EQ(float_to_fp16(1.0f), 0x3C00);
  EXPECT_EQ(float_to_fp16(-2.0f), 0xC000);
  EXPECT_EQ(float_to_fp16(0.1f), 0x2E66);
  EXPECT_EQ(float_to_fp16(65504.0f), 0x7BFF);
  EXPECT_EQ(float_to_fp16(65519.996f), 0x7BFF);  // just below the tie
  EXPECT_EQ(float_to_fp16(65520.0f), 0x7C00);    // the tie rounds to even: infinity
  EXPECT_EQ(float_to_fp16(1e10f), 0x7C00);
  EXPECT_EQ(float_to_fp16(-kInf), 0xFC00);
  EXPECT_EQ(float_to_fp16(std::ldexp(1.0f, -14)), 0x0400);  // smallest normal
  EXPECT_EQ(float_to_fp16(std::ldexp(1.0f, -24)), 0x0001);  // smallest subnormal
  EXPECT_EQ(float_to_fp16(std::ldexp(1.0f, -25)), 0x0000);  // tie with zero: even
  EXPECT_EQ(float_to_fp16(std::ldexp(1.0001f, -25)), 0x0001);
  EXPECT_EQ(float_to_fp16(std::ldexp(3.0f, -25)), 0x0002);  // 1.5 units: to even
  EXPECT_EQ(float_to_fp16(std::ldexp(5.0f, -25)), 0x0002);  // 2.5 units: to even
  EXPECT_EQ(float_to_fp16(-std::ldexp(1.0f, -30)), 0x8000);
  EXPECT_EQ(float_to_fp16(std::numeric_limits<float>::denorm_min()), 0x0000);
  // 1 + 2^-11 is the tie between 1 and 1 + 2^-10: even (1); 1 + 3 * 2^-11 goes up.
  EXPECT_EQ(float_to_fp16(1.0f + std::ldexp(1.0f, -11)), 0x3C00);
  EXPECT_EQ(float_to_fp16(1.0f + 3.0f * std::ldexp(1.0f, -11)), 0x3C02);
  // The largest subnormal rounding up becomes the smallest normal.
  EXPECT_EQ(float_to_fp16(std::ldexp(1023.75f, -24)), 0x0400);
  EXPECT_TRUE(is_nan16(float_to_fp16(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_TRUE(is_nan16(float_to_fp16(std::bit_cast<float>(0x7F800001u))));  // low payload
  EXPECT_TRUE(std::isnan(fp16_to_float(0x7E00)));
  EXPECT_EQ(fp16_to_float(0x7C00), kInf);
  EXPECT_EQ(fp16_to_float(0x0001), std::ldexp(1.0f, -24));
  EXPECT_EQ(fp16_to_float(0x03FF), std::ldexp(1023.0f, -24));
  EXPECT_EQ(std::bit_cast<uint32_t>(fp16_to_float(0x8000)), 0x80000000u);
}

TEST(Fp16Test, EveryHalfWidensExactlyAndNarrowsBack) {
  for (uint32_t h = 0; h <= 0xFFFF; ++h) {
    const uint16_t bits = static_cast<uint16_t>(h);
    const float f = fp16_to_float(bits);
    if (is_nan16(bits)) {
      EXPECT_TRUE(std::isnan(f));
      EXPECT_TRUE(is_nan16(float_to_fp16(f)));
      continue;
    }
    ASSERT_EQ(float_to_fp16(f), bits) << h;
  }
}

// Nearest, ties to even: no other half is closer, checked in double on many random floats.
TEST(Fp16Test, RoundsToNearestEven) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<uint32_t> bits(0,
                                               0x477FEFFFu);  // up to just below the overflow tie
  for (int i = 0; i < 200000; ++i) {
    const float f = std::bit_cast<float>(bits(rng));
    const uint16_t h = float_to_fp16(f);
    const double error = std::abs(static_cast<double>(fp16_to_float(h)) - f);
    for (int step : {-1, 1}) {
      const int other = static_cast<int>(h) + step;
      if (other < 0 || other > 0x7BFF) continue;
      const double other_error =
          std::abs(static_cast<double>(fp16_to_float(static_cast<uint16_t>(other))) - f);
      ASSERT_LE(error, other_error) << f;
      if (error == other_error) {
        ASSERT_EQ(h & 1, 0) << f;
      }
    }
  }
}

TEST(Bf16Test, KnownValues) {
  EXPECT_EQ(float_to_bf16(1.0f), 0x3F80);
  EXPECT_EQ(float_to_bf16(-0.0f), 0x8000);
  EXPECT_EQ(float_to_bf16(std::bit_cast<float>(0x3F808000u)), 0x3F80);  // tie: even
  EXPECT_EQ(float_to_bf16(std::bit_cast<float>(0x3F818000u)), 0x3F82);  // tie: even
  EXPECT_EQ(float_to_bf16(std::bit_cast<float>(0x3F808001u)), 0x3F81);
  EXPECT_EQ(float_to_bf16(std::numeric_limits<float>::max()), 0x7F80);  // overflows
  EXPECT_EQ(float_to_bf16(-kInf), 0xFF80);
  EXPECT_EQ(float_to_bf16(std::bit_cast<float>(0x00008000u)), 0x0000);  // subnormal tie: even
  EXPECT_EQ(float_to_bf16(std::bit_cast<float>(0x00018000u)), 0x0002);
  const uint16_t nan = float_to_bf16(std::bit_cast<float>(0x7F800001u));  // payload only low
  EXPECT_TRUE(std::isnan(bf16_to_float(nan)));
  EXPECT_EQ(bf16_to_float(0x4049), std::bit_cast<float>(0x40490000u));
}

TEST(Bf16Test, EveryValueNarrowsBack) {
  for (uint32_t h = 0; h <= 0xFFFF; ++h) {
    const uint16_t bits = static_cast<uint16_t>(h);
    const float f = bf16_to_float(bits);
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(bf16_to_float(float_to_bf16(f))));
      continue;
    }
    ASSERT_EQ(float_to_bf16(f), bits) << h;
  }
}

TEST(Fp16Test, TheTableWidensEveryPatternLikeTheFunction) {
  const float* table = fp16_table();
  EXPECT_EQ(table, fp16_table());
  for (uint32_t bits = 0; bits < 65536u; ++bits) {
    const float expected = fp16_to_float(static_cast<uint16_t>(bits));
    ASSERT_EQ(std::bit_cast<uint32_t>(table[bits]), std::bit_cast<uint32_t>(expected)) << bits;
  }
}

}  // namespace
}  // namespace mib
