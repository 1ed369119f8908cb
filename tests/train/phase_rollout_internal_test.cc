// Phase rollout bookkeeping: rows map to their frames, about the share of rows deep enough into
// their clip is chosen (the same on a resumed run), keys 6..12 read and write back unchanged and
// nothing else, and a step follows the runtime's phase rule.
// (An "internal" test: it includes the private code of src/train.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "phase_rollout.h"

namespace mib::train {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

FeatureLayout layout_with_phases(int channels) {
  FeatureDims dims;
  dims.joints = 3;
  dims.contacts = 2;
  dims.phase_channels = channels;
  return FeatureLayout(dims);
}

std::vector<DatasetSequence> two_sequences() {
  DatasetSequence a, b;
  a.first_sample = 10;  // listed out of order on purpose
  a.samples = 5;
  b.first_sample = 0;
  b.samples = 10;
  return {a, b};
}

TEST(PhaseRollout, RowsMapToTheirFrameInTheirSequence) {
  const SequenceFrames frames(two_sequences());
  EXPECT_EQ(frames.frame(0), 0);
  EXPECT_EQ(frames.frame(9), 9);
  EXPECT_EQ(frames.frame(10), 0);
  EXPECT_EQ(frames.frame(14), 4);
  EXPECT_EQ(frames.frame(15), -1);
  EXPECT_EQ(frames.frame(-1), -1);
}

TEST(PhaseRollout, ChoosesAboutTheShareWithStepsWithinTheClipAndTheSameAgain) {
  DatasetSequence one;
  one.first_sample = 0;
  one.samples = 100'000;
  const SequenceFrames frames({one});
  std::vector<long long> ids;
  for (long long i = 0; i < 4000; ++i) ids.push_back(i % 2 == 0 ? i * 7 : i % 3);
  const std::vector<RolloutRow> rows = phase_rollout_rows(0.3, 8, 23456, 2, 5, ids, frames);
  int deep = 0;
  for (const long long id : ids) deep += id >= 1;
  EXPECT_NEAR(static_cast<double>(rows.size()) / deep, 0.3, 0.03);
  std::vector<int> steps_seen(9, 0);
  for (const RolloutRow& row : rows) {
    const long long id = ids[static_cast<size_t>(row.position)];
    EXPECT_GE(row.steps, 1);
    EXPECT_LE(row.steps, std::min<long long>(8, id));  // never before the clip's first frame
    ++steps_seen[static_cast<size_t>(row.steps)];
  }
  for (int k = 1; k <= 8; ++k) EXPECT_GT(steps_seen[static_cast<size_t>(k)], 20) << k;
  const auto same = phase_rollout_rows(0.3, 8, 23456, 2, 5, ids, frames);
  ASSERT_EQ(same.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(same[i].position, rows[i].position);
    EXPECT_EQ(same[i].steps, rows[i].steps);
  }
  EXPECT_NE(phase_rollout_rows(0.3, 8, 23456, 3, 5, ids, frames).size(), 0u);
  EXPECT_TRUE(phase_rollout_rows(0.0, 8, 23456, 2, 5, ids, frames).empty());
}

// The phase pair of key `key`, channel `c` of an input row.
const float* pair_of(const FeatureLayout& layout, const std::vector<float>& x, int key, int c) {
  return x.data() + layout.block(InputBlock::kPhases).offset +
         (key * layout.dims().phase_channels + c) * 2;
}

std::vector<float> varied_row(const FeatureLayout& layout) {
  std::vector<float> x(static_cast<size_t>(layout.input_size()));
  for (size_t i = 0; i < x.size(); ++i) x[i] = 0.01f * static_cast<float>(i % 50) - 0.2f;
  return x;
}

TEST(PhaseRollout, BeforeAnyStepWritesBackTheNowAndFutureKeysAndNothingElse) {
  const FeatureLayout layout = layout_with_phases(2);
  const FeatureBlock& block = layout.block(InputBlock::kPhases);
  const std::vector<float> x = varied_row(layout);
  RolledPhases state(layout, 5);
  state.begin(x.data());
  EXPECT_EQ(state.steps_taken(), 0);
  std::vector<float> written(x.size(), 9.0f);
  state.write(written.data());
  const int first = block.offset + kFirstPhaseUpdateKey * 2 * 2;
  for (int i = 0; i < layout.input_size(); ++i) {
    if (i >= first && i < block.end()) {
      EXPECT_NEAR(written[static_cast<size_t>(i)], x[static_cast<size_t>(i)], 1e-6) << i;
    } else {
      EXPECT_EQ(written[static_cast<size_t>(i)], 9.0f) << i;
    }
  }
}

// An output whose phase update predicts `predicted` cycles, amplitude 0.7 and 1 Hz for every key
// and channel.
std::vector<float> output_predicting(const FeatureLayout& layout, double predicted) {
  const FeatureBlock& update = layout.block(OutputBlock::kPhaseUpdate);
  std::vector<float> y(static_cast<size_t>(layout.output_size()), 0.0f);
  for (int i = 0; i < kPhaseUpdateKeys * layout.dims().phase_channels; ++i) {
    float* item = y.data() + update.offset + 4 * i;
    item[0] = static_cast<float>(0.7 * std::sin(kTwoPi * predicted));
    item[1] = static_cast<float>(0.7 * std::cos(kTwoPi * predicted));
    item[2] = -0.7f;  // amplitudes and frequencies are taken as magnitudes
    item[3] = 1.0f;   // Hz
  }
  return y;
}

TEST(PhaseRollout, AStepAdvancesByThePredictedFrequencyAndMeetsThePredictionHalfway) {
  const FeatureLayout layout = layout_with_phases(1);
  std::vector<float> x(static_cast<size_t>(layout.input_size()), 0.0f);
  for (int k = 0; k < kFeatureKeys; ++k) {  // phase 0.1 everywhere, amplitude 1
    float* pair = x.data() + layout.block(InputBlock::kPhases).offset + 2 * k;
    pair[0] = static_cast<float>(std::sin(kTwoPi * 0.1));
    pair[1] = static_cast<float>(std::cos(kTwoPi * 0.1));
  }
  RolledPhases state(layout, 5);
  state.begin(x.data());
  state.step(output_predicting(layout, 0.4).data(), 0.1);
  for (const PhaseSample& p : state.keys()) {
    EXPECT_NEAR(p.phase, 0.3, 1e-5);  // advanced to 0.2, then halfway to 0.4
    EXPECT_NEAR(p.amplitude, 0.7, 1e-6);
    EXPECT_NEAR(p.frequency, 1.0, 1e-6);
  }
}

TEST(PhaseRollout, PastKeysWithinTheRolloutHoldTheNowKeyOfThatManyStepsAgo) {
  const FeatureLayout layout = layout_with_phases(1);
  const std::vector<float> x = varied_row(layout);
  RolledPhases state(layout, 2);  // a key every 2 frames
  state.begin(x.data());
  std::vector<float> now_keys;  // key 6's pair at each step's input
  for (int step = 0; step < 5; ++step) {
    std::vector<float> row = x;
    state.write(row.data());
    now_keys.push_back(pair_of(layout, row, 6, 0)[0]);
    state.step(output_predicting(layout, 0.1 * step).data(), 1.0 / 30.0);
  }
  std::vector<float> row = x;
  state.write(row.data());
  EXPECT_EQ(state.steps_taken(), 5);
  // Key 5 is 2 frames back, key 4 four: the now keys of steps 3 and 1; key 3 (6 frames back)
  // lies before the rollout and keeps the row's own.
  EXPECT_FLOAT_EQ(pair_of(layout, row, 5, 0)[0], now_keys[3]);
  EXPECT_FLOAT_EQ(pair_of(layout, row, 4, 0)[0], now_keys[1]);
  EXPECT_EQ(pair_of(layout, row, 3, 0)[0], pair_of(layout, x, 3, 0)[0]);
  EXPECT_NE(pair_of(layout, row, 5, 0)[0], pair_of(layout, x, 5, 0)[0]);
}

}  // namespace
}  // namespace mib::train
