// Training the residual interpolation (train/delta_trainer.h) on a synthetic swinging motion that
// interpolation cannot follow: the loss falls below the interpolation's, the exported model
// gives the trained network's poses, and a resumed run is the uninterrupted one.
#include "mib/train/delta_trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "core/test_clips.h"
#include "mib/core/pose_interpolation.h"
#include "mib/core/rotation.h"
#include "mib/offline/error.h"
#include "test_support.h"

namespace mib {
namespace {

// `frames` of the biped walking along +X while every joint swings about its own axis at 1.5 Hz.
Clip swinging_clip(int frames, double phase) {
  Clip clip;
  clip.skeleton = test::make_biped();
  clip.frame_time = 1.0 / 30.0;
  for (int f = 0; f < frames; ++f) {
    const double t = f * clip.frame_time;
    Pose pose;
    for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
      const double angle = 0.6 * std::sin(2.0 * kPi * 1.5 * t + phase + 0.7 * j);
      pose.rotations.push_back(quat_from_axis_angle(j % 3, angle));
      pose.translations.push_back(clip.skeleton.joint(j).offset);
    }
    pose.translations[0] += Vec3(100.0 * t, 4.0 * std::sin(2.0 * kPi * 3.0 * t), 0.0);
    clip.frames.push_back(std::move(pose));
  }
  return clip;
}

train::DeltaTrainOptions small_options() {
  train::DeltaTrainOptions options;
  options.context_frames = 3;
  options.control_points = 6;
  options.min_length = 4;
  options.max_length = 16;
  options.hidden = {64, 64};
  options.steps = 150;
  options.batch = 32;
  options.learning_rate = 3e-3;
  options.warmup_steps = 10;
  options.validation_windows = 128;
  options.validate_every = 50;
  options.threads = 1;
  return options;
}

// Every way of reading the input; with differences the exported first layer has them folded
// in, so the model file's network must still be the trained one.
class DeltaTrainerInputs : public ::testing::TestWithParam<std::tuple<bool, bool>> {};

TEST_P(DeltaTrainerInputs, LearnsWhatInterpolationMisses) {
  train::DeltaTrainOptions options = small_options();
  options.difference_inputs = std::get<0>(GetParam());
  options.global_positions = std::get<1>(GetParam());
  train::DeltaTrainer trainer(options, {swinging_clip(300, 0.0), swinging_clip(200, 1.0)},
                              {swinging_clip(150, 2.0)});
  const double interpolation = trainer.validation_loss();
  ASSERT_TRUE(std::isfinite(interpolation));
  int validations = 0;
  trainer.train([&](const train::DeltaStepReport& report) {
    if (std::isfinite(report.validation_loss)) ++validations;
    return true;
  });
  EXPECT_EQ(validations, 3);
  EXPECT_TRUE(trainer.finished());
  EXPECT_LT(trainer.best_validation_loss(), 0.6 * interpolation);

  // The exported model runs the same network: on a validation window it is closer to the truth
  // than the interpolation.
  const DeltaInterpolator network(trainer.best_model());
  const Clip test = swinging_clip(150, 2.0);
  const DeltaRequest request{std::span<const Pose>(test.frames.data() + 20, 3), &test.frames[36],
                             13};
  const std::vector<Pose> poses = network.in_between({&request, 1})[0];
  double model_error = 0.0, interp_error = 0.0;
  for (int k = 1; k <= 13; ++k) {
    const Pose& truth = test.frames[static_cast<size_t>(22 + k)];
    const Pose interp = interpolate_pose(test.frames[22], test.frames[36], k / 14.0);
    for (int j = 0; j < truth.num_joints(); ++j) {
      model_error +=
          quat_angle_between(poses[static_cast<size_t>(k - 1)].rotations[j], truth.rotations[j]);
      interp_error += quat_angle_between(interp.rotations[j], truth.rotations[j]);
    }
  }
  EXPECT_LT(model_error, 0.8 * interp_error);
}

// (difference inputs, global positions)
INSTANTIATE_TEST_SUITE_P(PosesDifferencesAndPositions, DeltaTrainerInputs,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool()));

TEST(DeltaTrainer, ScoringAFewFramesOfEachGapLearnsToo) {
  train::DeltaTrainOptions options = small_options();
  options.scored_frames = 3;  // of gaps of 4 to 16 frames
  train::DeltaTrainer trainer(options, {swinging_clip(300, 0.0), swinging_clip(200, 1.0)},
                              {swinging_clip(150, 2.0)});
  const double interpolation = trainer.validation_loss();
  trainer.train({});
  EXPECT_LT(trainer.best_validation_loss(), 0.6 * interpolation);
}

class DeltaTrainerCheckpoint : public test::ScratchDirTest {
 protected:
  // Trains `options` for 20 steps at once and again stopped at step 12, saved and resumed; the
  // two runs end with the same network. Returns the checkpoint of step 12.
  std::string expect_resume_is_uninterrupted(const train::DeltaTrainOptions& options,
                                             const std::vector<Clip>& clips) {
    train::DeltaTrainer whole(options, clips, clips);
    whole.train({});
    train::DeltaTrainer first(options, clips, clips);
    first.train([](const train::DeltaStepReport& report) { return report.step < 12; });
    EXPECT_EQ(first.steps_done(), 12);
    const std::string checkpoint = (dir_ / "run.ckpt").string();
    first.save_checkpoint(checkpoint);
    train::DeltaTrainer second(options, clips, clips);
    second.resume(checkpoint);
    EXPECT_EQ(second.steps_done(), 12);
    second.train({});
    const DeltaModel a = whole.best_model(), b = second.best_model();
    EXPECT_EQ(a.networks[0].layers.size(), b.networks[0].layers.size());
    for (size_t l = 0; l < std::min(a.networks[0].layers.size(), b.networks[0].layers.size());
         ++l) {
      EXPECT_LT(
          (a.networks[0].layers[l].weight - b.networks[0].layers[l].weight).cwiseAbs().maxCoeff(),
          1e-5)
          << l;
    }
    EXPECT_DOUBLE_EQ(whole.best_validation_loss(), second.best_validation_loss());
    return checkpoint;
  }
};

TEST_F(DeltaTrainerCheckpoint, AResumedRunIsTheUninterruptedOne) {
  train::DeltaTrainOptions options = small_options();
  options.steps = 20;
  options.validate_every = 10;
  const std::vector<Clip> clips = {swinging_clip(200, 0.0)};
  const std::string checkpoint = expect_resume_is_uninterrupted(options, clips);

  // Other options or other data are refused by name.
  options.batch = 16;
  train::DeltaTrainer other(options, clips, clips);
  EXPECT_THROW(
      {
        try {
          other.resume(checkpoint);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("other options"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
  train::DeltaTrainer other_data(small_options(), {swinging_clip(210, 0.0)}, clips);
  EXPECT_THROW(other_data.resume(checkpoint), Error);
  EXPECT_THROW(other_data.resume((dir_ / "none.ckpt").string()), Error);
}

// Dropout, input noise and time warping are drawn per step too, so a resumed run is still the
// uninterrupted one; the exported model has just the linear layers and validation runs without
// either.
TEST_F(DeltaTrainerCheckpoint, DropoutAndInputNoiseResumeExactly) {
  train::DeltaTrainOptions options = small_options();
  options.steps = 20;
  options.validate_every = 10;
  options.dropout = 0.2;
  options.input_noise = 0.3;
  options.time_warp = 0.25;
  options.weight_average = 0.95;
  const std::vector<Clip> clips = {swinging_clip(200, 0.0)};
  expect_resume_is_uninterrupted(options, clips);
  train::DeltaTrainer trainer(options, clips, clips);
  EXPECT_EQ(trainer.best_model().networks[0].layers.size(), options.hidden.size() + 1);
  EXPECT_DOUBLE_EQ(trainer.validation_loss(), trainer.validation_loss());
}

TEST(DeltaTrainer, RegularisedTrainingStillLearns) {
  train::DeltaTrainOptions options = small_options();
  options.dropout = 0.1;
  options.input_noise = 0.1;
  options.time_warp = 0.2;
  options.weight_average = 0.9;
  train::DeltaTrainer trainer(options, {swinging_clip(300, 0.0), swinging_clip(200, 1.0)},
                              {swinging_clip(150, 2.0)});
  const double interpolation = trainer.validation_loss();
  trainer.train({});
  EXPECT_LT(trainer.best_validation_loss(), 0.7 * interpolation);
}

// Each regulariser changes what is trained: none of them is silently a no-op.
TEST(DeltaTrainer, EachRegulariserChangesTheTraining) {
  auto trained_weights = [](const train::DeltaTrainOptions& options) {
    train::DeltaTrainer trainer(options, {swinging_clip(300, 0.0)}, {});
    trainer.train({});
    return trainer.current_model().networks[0].layers.back().weight;
  };
  train::DeltaTrainOptions plain = small_options();
  plain.steps = 5;
  plain.time_warp = 0.0;  // on by default
  const Eigen::MatrixXf reference = trained_weights(plain);
  EXPECT_EQ((trained_weights(plain) - reference).cwiseAbs().maxCoeff(), 0.0f);
  for (int which = 0; which < 5; ++which) {
    train::DeltaTrainOptions options = plain;
    if (which == 0) options.dropout = 0.2;
    if (which == 1) options.input_noise = 0.2;
    if (which == 2) options.time_warp = 0.3;
    if (which == 3) options.weight_average = 0.9;  // the same steps, the average exported
    if (which == 4) options.rotation_weight = 0.25;
    EXPECT_GT((trained_weights(options) - reference).cwiseAbs().maxCoeff(), 1e-6f) << which;
  }
}

// The loss is the position term plus rotation_weight times the rotation term: before training
// (the network's correction starts at zero, so every run scores the interpolation) the
// validation loss is linear in the weight, and the rotation term is not nothing.
TEST(DeltaTrainer, TheRotationWeightScalesTheRotationTermOfTheLoss) {
  auto untrained_loss = [](double rotation_weight) {
    train::DeltaTrainOptions options = small_options();
    options.rotation_weight = rotation_weight;
    train::DeltaTrainer trainer(options, {swinging_clip(300, 0.0)}, {swinging_clip(150, 2.0)});
    return trainer.validation_loss();
  };
  const double positions = untrained_loss(0.0);
  const double once = untrained_loss(1.0);
  const double twice = untrained_loss(2.0);
  EXPECT_GT(once - positions, 0.1 * positions);
  EXPECT_NEAR(twice - once, once - positions, 1e-5 * once);
}

TEST(DeltaTrainer, BadOptionsAndDataAreNamed) {
  train::DeltaTrainOptions options = small_options();
  options.max_length = 2;
  EXPECT_THROW(train::DeltaTrainer(options, {swinging_clip(100, 0.0)}, {}), Error);
  // No clip holds a window (3 + 4 + 1 frames).
  EXPECT_THROW(train::DeltaTrainer(small_options(), {swinging_clip(6, 0.0)}, {}), Error);
  Clip other = swinging_clip(100, 0.0);
  other.skeleton.mutable_joint(1).name = "Chest";
  EXPECT_THROW(train::DeltaTrainer(small_options(), {swinging_clip(100, 0.0), other}, {}), Error);
  options = small_options();
  options.dropout = 1.0;
  EXPECT_THROW(train::DeltaTrainer(options, {swinging_clip(100, 0.0)}, {}), Error);
  options = small_options();
  options.input_noise = -0.1;
  EXPECT_THROW(train::DeltaTrainer(options, {swinging_clip(100, 0.0)}, {}), Error);
  options = small_options();
  options.time_warp = 2.0;
  EXPECT_THROW(train::DeltaTrainer(options, {swinging_clip(100, 0.0)}, {}), Error);
  options = small_options();
  options.rotation_weight = -1.0;
  EXPECT_THROW(train::DeltaTrainer(options, {swinging_clip(100, 0.0)}, {}), Error);
}

}  // namespace
}  // namespace mib
