// The Periodic Autoencoder on a synthetic walk whose joints oscillate at a known frequency:
// training finds the frequency, the phase advances with time, and checkpoints resume exactly.
#include "mib/train/pae_trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "mib/offline/error.h"
#include "synthetic_walk.h"

namespace mib::train {
namespace {

constexpr double kFrequency = 1.5;

// The default network (5 channels, 2 s windows, batch 32) with a learning rate 30 times the
// default and one 12-epoch cosine cycle, so that it converges on 360 windows in a few seconds.
PaeOptions small_options() {
  PaeOptions options;
  options.epochs = 12;
  options.learning_rate = 3e-3;
  options.restart_period = 12;
  options.max_windows_per_epoch = 0;
  return options;
}

// The channel with the highest mean amplitude.
int dominant_channel(const PhaseSeries& series) {
  int best = 0;
  for (int c = 1; c < series.num_channels(); ++c) {
    if (series.amplitude.col(c).mean() > series.amplitude.col(best).mean()) best = c;
  }
  return best;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

// One test, so that ctest (which runs each test in its own process) trains only once.
TEST(PaeTrainer, LearnsTheFrequencyAndPhaseOfASyntheticWalk) {
  set_torch_threads(1);
  const std::vector<PaeClip> clips =
      test::synthetic_pae_clips(test::make_synthetic_walk(kFrequency, 6.0), true);
  const PaeOptions options = small_options();
  const PaeDataset dataset(clips, window_samples(options.window_s, 30.0));
  ASSERT_EQ(dataset.num_windows(), 360);
  PaeTrainer trainer(options, dataset.num_joints(), 30.0);
  while (!trainer.finished()) {
    const PaeEpochReport report = trainer.train_epoch(dataset);
    std::printf("epoch %d: loss %.5f, lr %.2e, %.2f s\n", report.epoch + 1, report.loss,
                report.learning_rate, report.seconds);
  }
  const std::vector<double>& losses = trainer.loss_history();
  ASSERT_EQ(losses.size(), static_cast<size_t>(options.epochs));
  EXPECT_LT(losses.back(), 0.5 * losses.front()) << "the loss should fall";

  const PhaseSeries series = trainer.model().extract(clips.front().curves);
  for (int k = 0; k < series.num_channels(); ++k) {
    std::printf("channel %d: amplitude %.3f, mean frequency %.3f Hz\n", k,
                series.amplitude.col(k).mean(), series.frequency.col(k).mean());
  }
  const int c = dominant_channel(series);
  std::vector<double> frequencies;
  for (int f = 0; f < series.num_frames(); ++f) frequencies.push_back(series.frequency(f, c));
  std::printf("dominant channel %d: median frequency %.3f Hz\n", c, median(frequencies));
  EXPECT_NEAR(median(frequencies), kFrequency, 0.05 * kFrequency)
      << "the dominant channel's frequency";

  // The phase moves forward on every frame, by f / fps on average.
  double total = 0.0;
  int backwards = 0;
  for (int f = 0; f + 1 < series.num_frames(); ++f) {
    const float step = phase_difference(series.phase(f, c), series.phase(f + 1, c));
    backwards += step <= 0.0f;
    total += step;
  }
  EXPECT_EQ(backwards, 0) << "frames where the dominant phase does not advance";
  EXPECT_NEAR(total / (series.num_frames() - 1), kFrequency / 30.0, 0.1 * kFrequency / 30.0)
      << "mean phase advance per frame";
}

TEST(PaeTrainer, ResumingACheckpointGivesTheSameWeights) {
  set_torch_threads(1);
  const std::vector<PaeClip> clips =
      test::synthetic_pae_clips(test::make_synthetic_walk(kFrequency, 4.0), true);
  PaeOptions options = small_options();
  options.epochs = 3;
  options.restart_period = 2;  // the resumed epoch starts a new cosine cycle
  options.max_windows_per_epoch = 100;
  const PaeDataset dataset(clips, window_samples(options.window_s, 30.0));

  PaeTrainer straight(options, dataset.num_joints(), 30.0);
  while (!straight.finished()) straight.train_epoch(dataset);

  const std::string path = (std::filesystem::path(MIB_BINARY_DIR) / "pae_resume_test.pt").string();
  {
    PaeTrainer first(options, dataset.num_joints(), 30.0);
    first.train_epoch(dataset);
    first.train_epoch(dataset);
    first.save(path);
  }
  PaeTrainer resumed = PaeTrainer::resume(path);
  EXPECT_EQ(resumed.epochs_done(), 2);
  EXPECT_EQ(resumed.data_fingerprint(), dataset.fingerprint());
  resumed.train_epoch(dataset);
  EXPECT_TRUE(resumed.finished());
  EXPECT_EQ(resumed.parameters(), straight.parameters());
  EXPECT_EQ(resumed.loss_history(), straight.loss_history());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace mib::train
