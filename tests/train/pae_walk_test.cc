// The PAE on a real walk (Bandai Namco dataset-1_walk_normal_001, 6.5 s): after a short training
// the dominant phase advances monotonically, and its frequency matches the gait measured from the
// foot contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "mib/core/motion_sequence.h"
#include "mib/offline/bvh.h"
#include "mib/offline/profile_io.h"
#include "mib/train/pae_dataset.h"
#include "mib/train/pae_input.h"
#include "mib/train/pae_trainer.h"
#include "test_support.h"

namespace mib::train {
namespace {

constexpr const char* kWalk = "bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh";

// Gait cycles per second of one foot: contact onsets counted between the first and the last
// onset, so partial cycles at the clip ends do not count. An onset needs the foot off the ground
// for the 3 frames before it: the labels flicker for a frame now and then.
double stride_frequency(const MotionSequence& sequence, int sensor) {
  std::vector<int> onsets;
  for (int f = 3; f < sequence.num_frames(); ++f) {
    bool lifted = true;
    for (int k = 1; k <= 3; ++k) lifted = lifted && sequence.contacts[f - k][sensor] < 0.5f;
    if (sequence.contacts[f][sensor] > 0.5f && lifted) onsets.push_back(f);
  }
  if (onsets.size() < 2) return 0.0;
  return static_cast<double>(onsets.size() - 1) * sequence.fps() / (onsets.back() - onsets.front());
}

TEST(PaeWalk, DominantPhaseFollowsTheGait) {
  MIB_REQUIRE_DATA(kWalk);
  set_torch_threads(1);
  const std::string path = test::data_path(kWalk);
  const SkeletonProfile profile =
      read_profile(std::string(MIB_SOURCE_DIR) + "/profiles/bandai-namco.json");
  PaeOptions options;
  // A small model trained hard: 3 channels, one 12-epoch cosine cycle at 30 times the default
  // learning rate, about ten seconds.
  options.channels = 3;
  options.epochs = 12;
  options.restart_period = 12;
  options.learning_rate = 3e-3;
  options.max_windows_per_epoch = 0;
  const std::vector<PaeClip> clips = read_pae_clips({path}, profile, options.cutoff_hz, true, 1);
  ASSERT_EQ(clips.size(), 2u);
  const PaeDataset dataset(clips, window_samples(options.window_s, profile.frame_rate));
  PaeTrainer trainer(options, dataset.num_joints(), profile.frame_rate);
  while (!trainer.finished()) trainer.train_epoch(dataset);
  const PhaseSeries phases = trainer.model().extract(clips[0].curves);

  MotionSequence sequence;
  std::string error;
  ASSERT_TRUE(build_motion_sequence(read_bvh(path), profile, {}, &sequence, &error)) << error;
  // Foot_L and Foot_R are the profile's sensors 3 and 4.
  const double stride = 0.5 * (stride_frequency(sequence, 3) + stride_frequency(sequence, 4));
  ASSERT_GT(stride, 0.5);
  ASSERT_LT(stride, 1.5);

  int dominant = 0;
  for (int c = 1; c < phases.num_channels(); ++c) {
    if (phases.amplitude.col(c).mean() > phases.amplitude.col(dominant).mean()) dominant = c;
  }
  std::vector<float> frequencies(phases.frequency.col(dominant).data(),
                                 phases.frequency.col(dominant).data() + phases.num_frames());
  std::sort(frequencies.begin(), frequencies.end());
  const double frequency = frequencies[frequencies.size() / 2];
  std::printf(
      "stride (contact cycles of one foot) %.3f Hz, steps %.3f Hz; dominant channel %d: "
      "median frequency %.3f Hz\n",
      stride, 2.0 * stride, dominant, frequency);
  for (int c = 0; c < phases.num_channels(); ++c) {
    std::printf("  channel %d: amplitude %.3f, mean frequency %.3f Hz\n", c,
                phases.amplitude.col(c).mean(), phases.frequency.col(c).mean());
  }
  // The dominant channel locks onto the stride (a cycle per left-right pair of steps: the limbs
  // swing once per stride) or onto the steps (the body bobs once per step); which one depends on
  // the channel count and the training (this configuration finds the stride, about 10 % fast;
  // 5 channels trained longer made a step-rate channel the largest). Either is a gait phase.
  const double stride_error = std::abs(frequency - stride) / stride;
  const double step_error = std::abs(frequency - 2.0 * stride) / (2.0 * stride);
  std::printf("locks onto the %s\n", stride_error < step_error ? "stride" : "steps");
  EXPECT_LT(std::min(stride_error, step_error), 0.2);

  // Inside the clip (half a window from its ends, where windows repeat the end frames) the phase
  // only moves forward.
  const int margin = dataset.window_samples() / 2;
  int backwards = 0;
  for (int f = margin; f + 1 < phases.num_frames() - margin; ++f) {
    backwards += phase_difference(phases.phase(f, dominant), phases.phase(f + 1, dominant)) <= 0.0f;
  }
  EXPECT_EQ(backwards, 0);
}

}  // namespace
}  // namespace mib::train
