// PAE input: window sizes, clamped windows, dataset indexing, options and their JSON form.
#include "mib/train/pae_input.h"

#include <gtest/gtest.h>

#include "mib/offline/error.h"
#include "mib/train/pae_dataset.h"
#include "mib/train/pae_options.h"
#include "synthetic_walk.h"

namespace mib::train {
namespace {

// Curves whose value encodes (frame, channel): 100 * frame + channel.
Eigen::MatrixXf numbered_curves(int frames, int joints) {
  Eigen::MatrixXf curves(frames, 3 * joints);
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < 3 * joints; ++c) curves(f, c) = static_cast<float>(100 * f + c);
  }
  return curves;
}

PaeClip numbered_clip(const std::string& path, int frames, int joints = 2) {
  PaeClip clip;
  clip.path = path;
  clip.num_joints = joints;
  clip.curves = numbered_curves(frames, joints);
  return clip;
}

TEST(PaeInput, WindowSamplesHaveACentre) {
  EXPECT_EQ(window_samples(2.0, 30.0), 61);
  EXPECT_EQ(window_samples(2.0, 60.0), 121);
  EXPECT_EQ(window_samples(1.5, 25.0), 39);  // 37.5 frames rounds to an even 38
  EXPECT_EQ(window_samples(0.01, 30.0), 3);  // never less than one sample each side
}

TEST(PaeInput, WindowsAreChannelMajorAndClampedAtTheEnds) {
  const Eigen::MatrixXf curves = numbered_curves(4, 1);
  std::vector<float> window(3 * 5);
  copy_pae_window(curves, 0, 5, window.data());
  // Channel 1 around frame 0: frames -2, -1, 0, 1, 2 clamp to 0, 0, 0, 1, 2.
  EXPECT_EQ(std::vector<float>(window.begin() + 5, window.begin() + 10),
            (std::vector<float>{1, 1, 1, 101, 201}));
  copy_pae_window(curves, 3, 5, window.data());
  EXPECT_EQ(std::vector<float>(window.begin() + 10, window.end()),
            (std::vector<float>{102, 202, 302, 302, 302}));
}

TEST(PaeInput, CurvesOfTheSyntheticWalkAreLowPassedVelocities) {
  const std::vector<PaeClip> raw =
      test::synthetic_pae_clips(test::make_synthetic_walk(1.5, 4.0), false, 0.0);
  const std::vector<PaeClip> filtered =
      test::synthetic_pae_clips(test::make_synthetic_walk(1.5, 4.0), false, 3.25);
  ASSERT_EQ(raw.size(), 1u);
  ASSERT_EQ(raw[0].curves.rows(), 120);
  ASSERT_EQ(raw[0].curves.cols(), 3 * raw[0].num_joints);
  // The hips' own velocity in the root frame: the 3 cm bob at 1.5 Hz, 0.03 * 2 pi 1.5 = 0.28 m/s
  // at most; the forward motion is the root's, so it cancels.
  EXPECT_LT(raw[0].curves.col(0).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_NEAR(raw[0].curves.col(1).cwiseAbs().maxCoeff(), 0.283, 0.01);
  // A 1.5 Hz sinusoid passes a 3.25 Hz low-pass almost unchanged.
  EXPECT_NEAR(filtered[0].curves.col(1).cwiseAbs().maxCoeff(), 0.283, 0.02);
}

TEST(PaeDataset, NumbersWindowsClipAfterClip) {
  const std::vector<PaeClip> clips = {numbered_clip("a.bvh", 3), numbered_clip("b.bvh", 1),
                                      numbered_clip("c.bvh", 4)};
  const PaeDataset all(clips, 3);
  EXPECT_EQ(all.num_clips(), 3);
  EXPECT_EQ(all.num_windows(), 8);
  EXPECT_EQ(all.window_size(), 6 * 3);
  const long long indices[] = {3, 4};  // b's only frame, then c's first
  std::vector<float> out(2 * all.window_size());
  all.fill(indices, 2, out.data());
  EXPECT_EQ(out[0], 0.0f);                        // b, channel 0, clamped frame 0
  EXPECT_EQ(out[all.window_size() + 2], 100.0f);  // c, channel 0, frame 1

  // Clips shorter than min_frames are left out and counted.
  const PaeDataset long_only(clips, 3, 3);
  EXPECT_EQ(long_only.num_clips(), 2);
  EXPECT_EQ(long_only.num_skipped(), 1);
  EXPECT_EQ(long_only.num_windows(), 7);
  EXPECT_NE(long_only.fingerprint(), all.fingerprint());
}

TEST(PaeDataset, RejectsClipsOfDifferentSkeletons) {
  const std::vector<PaeClip> clips = {numbered_clip("a.bvh", 3, 2), numbered_clip("b.bvh", 3, 3)};
  EXPECT_THROW(PaeDataset(clips, 3), Error);
}

TEST(PaeOptions, DefaultsFollowTheReference) {
  const PaeOptions options = default_options();
  EXPECT_EQ(options.channels, 5);
  EXPECT_EQ(options.window_s, 2.0);
  EXPECT_EQ(options.batch_size, 32);
  EXPECT_EQ(options.learning_rate, 1e-4);
  EXPECT_EQ(options.weight_decay, 1e-4);
  EXPECT_EQ(options.restart_period, 10);
  EXPECT_EQ(options.restart_multiplier, 2);
  EXPECT_EQ(options.epochs, 10);
  EXPECT_EQ(options.seed, 23456u);
  EXPECT_EQ(options.cutoff_hz, 3.25);
  EXPECT_EQ(validate_options(options), "");
}

TEST(PaeOptions, JsonRoundTripsAndChecksRanges) {
  PaeOptions options;
  options.channels = 7;
  options.window_s = 1.25;
  options.max_windows_per_epoch = 12345;
  options.seed = 18446744073709551615ULL;
  const PaeOptions back = parse_options_json(format_options_json(options), "test");
  EXPECT_EQ(back.channels, 7);
  EXPECT_EQ(back.window_s, 1.25);
  EXPECT_EQ(back.max_windows_per_epoch, 12345);
  EXPECT_EQ(back.seed, options.seed);
  // Missing keys keep their defaults; bad values and malformed text name the source.
  EXPECT_EQ(parse_options_json("{\"channels\": 3}", "test").epochs, 10);
  EXPECT_THROW(parse_options_json("{\"channels\": 0}", "test"), Error);
  EXPECT_THROW(parse_options_json("{\"channels\": \"five\"}", "test"), Error);
  EXPECT_THROW(parse_options_json("[1, 2]", "test"), Error);
  EXPECT_THROW(parse_options_json("{", "test"), Error);
  options = PaeOptions{};
  options.batch_size = 1;
  EXPECT_NE(validate_options(options).find("batch"), std::string::npos);
}

}  // namespace
}  // namespace mib::train
