// Phase jitter: about the share of rows, only the phase columns, one turn and one amplitude factor
// per channel for all its keys (within the limits), the same rows again on a resumed run.
// (An "internal" test: it includes the private code of src/train.)
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "phase_jitter.h"

namespace mib::train {
namespace {

// A row: 3 columns before the phase block, 4 keys x 2 channels x (sin, cos), 2 columns after.
constexpr int kBefore = 3, kKeys = 4, kChannels = 2, kAfter = 2;
constexpr int kPhaseSize = kKeys * kChannels * 2, kColumns = kBefore + kPhaseSize + kAfter;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

double amplitude_of(int channel) { return 0.5 + channel; }
double phase_of(int key, int channel) { return 0.07 * key + 0.3 * channel; }  // cycles

std::vector<float> rows(int n) {
  std::vector<float> x(static_cast<size_t>(n * kColumns), 7.0f);
  for (int i = 0; i < n; ++i) {
    float* phases = x.data() + i * kColumns + kBefore;
    for (int k = 0; k < kKeys; ++k) {
      for (int c = 0; c < kChannels; ++c) {
        phases[(k * kChannels + c) * 2] =
            static_cast<float>(amplitude_of(c) * std::sin(kTwoPi * phase_of(k, c)));
        phases[(k * kChannels + c) * 2 + 1] =
            static_cast<float>(amplitude_of(c) * std::cos(kTwoPi * phase_of(k, c)));
      }
    }
  }
  return x;
}

// The turn in (-0.5, 0.5] cycles from `from` to `to`.
double turn_between(double from, double to) { return std::remainder(to - from, 1.0); }

TEST(PhaseJitter, TurnsAndScalesEachChannelAsAWholeWithinTheLimits) {
  const int n = 4000;
  const PhaseJitter jitter{0.4, 0.1, 0.3};
  const std::vector<float> before = rows(n);
  std::vector<float> x = before;
  const int jittered =
      jitter_phase_rows(jitter, 23456, 3, 9, n, kColumns, kBefore, kKeys, kChannels, x.data());
  EXPECT_NEAR(jittered / static_cast<double>(n), 0.4, 0.03);
  int changed_rows = 0;
  double largest_turn = 0.0, smallest_scale = 2.0, largest_scale = 0.0;
  for (int i = 0; i < n; ++i) {
    const float* row = x.data() + i * kColumns;
    const float* old = before.data() + i * kColumns;
    for (int col = 0; col < kBefore; ++col) EXPECT_EQ(row[col], 7.0f);
    for (int col = kBefore + kPhaseSize; col < kColumns; ++col) EXPECT_EQ(row[col], 7.0f);
    bool changed = false;
    for (int col = kBefore; col < kBefore + kPhaseSize; ++col) changed |= row[col] != old[col];
    changed_rows += changed;
    if (!changed) continue;
    for (int c = 0; c < kChannels; ++c) {
      const float* first = row + kBefore + c * 2;
      const double turn = turn_between(phase_of(0, c), std::atan2(first[0], first[1]) / kTwoPi);
      const double scale = std::hypot(first[0], first[1]) / amplitude_of(c);
      largest_turn = std::max(largest_turn, std::abs(turn));
      smallest_scale = std::min(smallest_scale, scale);
      largest_scale = std::max(largest_scale, scale);
      for (int k = 1; k < kKeys; ++k) {
        const float* pair = row + kBefore + (k * kChannels + c) * 2;
        EXPECT_NEAR(turn_between(phase_of(k, c), std::atan2(pair[0], pair[1]) / kTwoPi), turn, 1e-5)
            << "row " << i << " channel " << c << " key " << k;
        EXPECT_NEAR(std::hypot(pair[0], pair[1]) / amplitude_of(c), scale, 1e-5);
      }
    }
  }
  EXPECT_EQ(changed_rows, jittered);
  // Within the limits, and using most of them.
  EXPECT_LE(largest_turn, 0.1 + 1e-6);
  EXPECT_GT(largest_turn, 0.09);
  EXPECT_GE(smallest_scale, 0.7 - 1e-6);
  EXPECT_LT(smallest_scale, 0.72);
  EXPECT_LE(largest_scale, 1.3 + 1e-6);
  EXPECT_GT(largest_scale, 1.28);
}

TEST(PhaseJitter, SameRowsForTheSameBatchOtherRowsForAnother) {
  const PhaseJitter jitter{0.5, 0.1, 0.4};
  std::vector<float> a = rows(256), b = rows(256), c = rows(256);
  jitter_phase_rows(jitter, 1, 2, 3, 256, kColumns, kBefore, kKeys, kChannels, a.data());
  jitter_phase_rows(jitter, 1, 2, 3, 256, kColumns, kBefore, kKeys, kChannels, b.data());
  jitter_phase_rows(jitter, 1, 2, 4, 256, kColumns, kBefore, kKeys, kChannels, c.data());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(PhaseJitter, NoneAllAndNoPhases) {
  std::vector<float> x = rows(64);
  EXPECT_EQ(jitter_phase_rows({0.0, 0.1, 0.4}, 1, 0, 0, 64, kColumns, kBefore, kKeys, kChannels,
                              x.data()),
            0);
  EXPECT_EQ(x, rows(64));
  EXPECT_EQ(jitter_phase_rows({1.0, 0.1, 0.4}, 1, 0, 0, 64, kColumns, kBefore, kKeys, 0, x.data()),
            0);
  EXPECT_EQ(x, rows(64));
  EXPECT_EQ(jitter_phase_rows({1.0, 0.1, 0.4}, 1, 0, 0, 64, kColumns, kBefore, kKeys, kChannels,
                              x.data()),
            64);
  EXPECT_NE(x, rows(64));
}

}  // namespace
}  // namespace mib::train
