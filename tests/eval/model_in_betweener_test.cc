// The shipped model as an evaluation method, on an example clip: it answers every request with
// its own motion, and its arrival pose is its prediction on the key's frame before the snap onto
// the key (what target reach measures), not the corrected output.
#include "mib/eval/model_in_betweener.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/eval/eval_clips.h"
#include "mib/offline/error.h"
#include "mib/runtime/model.h"
#include "test_support.h"

namespace mib::eval {
namespace {

const std::string kModel = std::string(MIB_SOURCE_DIR) + "/models/bandai-namco.mib";

TEST(ModelNames, AreTheStemsUnlessTwoShareOneThenTheFolderTellsThemApart) {
  EXPECT_EQ(model_names({"models/lafan1.mib", "out/bandai.mib"}),
            (std::vector<std::string>{"lafan1", "bandai"}));
  EXPECT_EQ(model_names({"runs/long/lafan1.mib", "runs/jitter/lafan1.mib", "models/dog.mib"}),
            (std::vector<std::string>{"long-lafan1", "jitter-lafan1", "dog"}));
  EXPECT_EQ(model_names({"lafan1.mib", "other/lafan1.mib"}),
            (std::vector<std::string>{"lafan1", "other-lafan1"}));
  EXPECT_TRUE(model_names({}).empty());
}

TEST(ModelNames, TheSameFileTwiceIsAnErrorNamingBoth) {
  try {
    model_names({"models/lafan1.mib", "models/./lafan1.mib"});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(
        std::string(e.what()).find("--model models/lafan1.mib and --model models/./lafan1.mib"),
        std::string::npos)
        << e.what();
  }
}

// Mean distance (clip units) of the joints of two poses of `skeleton`.
double mean_joint_distance(const Skeleton& skeleton, const Pose& a, const Pose& b) {
  GlobalPose ga, gb;
  forward_kinematics(skeleton, a, &ga);
  forward_kinematics(skeleton, b, &gb);
  double sum = 0.0;
  for (size_t j = 0; j < ga.positions.size(); ++j)
    sum += (ga.positions[j] - gb.positions[j]).norm();
  return sum / static_cast<double>(ga.positions.size());
}

TEST(ModelInBetweener, ArrivalIsThePredictionBeforeTheCorrection) {
  const std::vector<EvalClip> clips =
      read_eval_clips({std::string(MIB_SOURCE_DIR) + "/examples/walk_normal.bvh"}, 1);
  ASSERT_EQ(clips.size(), 1u);
  const Clip& clip = clips[0].clip;
  constexpr int kContext = 10;
  constexpr int kLength = 30;
  ASSERT_GT(clip.num_frames(), kContext + kLength + 1);
  const std::span<const Pose> frames(clip.frames);

  ModelInBetweener model(kModel, ControllerOptions{}, 1);
  InBetweenBatch batch;
  batch.skeleton = &clip.skeleton;
  batch.frame_time = clip.frame_time;
  const Pose& target = clip.frames[kContext + kLength];
  batch.requests.push_back({frames.first(kContext), &target, kLength, {}});
  std::vector<InBetweenAnswer> answers;
  model.in_between(batch, &answers);
  ASSERT_EQ(answers.size(), 1u);
  ASSERT_EQ(answers[0].poses.size(), static_cast<size_t>(kLength));
  ASSERT_EQ(answers[0].arrival.num_joints(), clip.skeleton.num_joints());

  // The network does not land exactly on the key (centimetres, file units are cm), but near it.
  const double arrival_cm = mean_joint_distance(clip.skeleton, answers[0].arrival, target);
  EXPECT_GT(arrival_cm, 0.1);
  EXPECT_LT(arrival_cm, 60.0);
  // It continues the motion: one walking frame from the last returned pose (which the output's
  // blend has pulled toward the key, so the two are not equal either).
  const double step_cm =
      mean_joint_distance(clip.skeleton, answers[0].arrival, answers[0].poses.back());
  EXPECT_GT(step_cm, 0.01);
  EXPECT_LT(step_cm, 15.0);
}

TEST(ModelInBetweener, FootIkModesSetTheControllerAndNameTheVariant) {
  for (const FootIkMode mode : {FootIkMode::kOff, FootIkMode::kAnkles, FootIkMode::kFeet,
                                FootIkMode::kToes, FootIkMode::kOutputToes}) {
    FootIkMode parsed = FootIkMode::kOff;
    ASSERT_TRUE(parse_foot_ik_mode(foot_ik_mode_name(mode), &parsed));
    EXPECT_EQ(parsed, mode);
    ControllerOptions options;
    set_foot_ik_mode(mode, &options);
    EXPECT_EQ(foot_ik_mode(options), mode) << foot_ik_mode_name(mode);
    const ModelInBetweener model(kModel, options, 1);
    if (mode == FootIkMode::kFeet) {
      EXPECT_EQ(model.name(), "bandai-namco");  // the runtime's default: no suffix
    } else {
      EXPECT_EQ(model.name(), std::string("bandai-namco-ik-") + foot_ik_mode_name(mode));
    }
  }
  EXPECT_EQ(foot_ik_mode(ControllerOptions{}), FootIkMode::kFeet);
  FootIkMode mode;
  EXPECT_FALSE(parse_foot_ik_mode("heels", &mode));
}

// Toe tips planted on the output alone leave the network's motion as it was: every joint but
// the legs' turns exactly as with the feet locked only, since the network reads the same poses;
// planted on the pose the network reads, they change the motion above the legs too.
TEST(ModelInBetweener, OutputToesMoveOnlyTheLegs) {
  const std::vector<EvalClip> clips =
      read_eval_clips({std::string(MIB_SOURCE_DIR) + "/examples/walk_normal.bvh"}, 1);
  ASSERT_EQ(clips.size(), 1u);
  const Clip& clip = clips[0].clip;
  constexpr int kContext = 10;
  constexpr int kLength = 40;
  ASSERT_GT(clip.num_frames(), kContext + kLength + 1);
  const std::span<const Pose> frames(clip.frames);
  auto run = [&](FootIkMode mode) {
    ControllerOptions options;
    set_foot_ik_mode(mode, &options);
    ModelInBetweener model(kModel, options, 1);
    InBetweenBatch batch;
    batch.skeleton = &clip.skeleton;
    batch.frame_time = clip.frame_time;
    batch.requests.push_back(
        {frames.first(kContext), &clip.frames[kContext + kLength], kLength, {}});
    std::vector<InBetweenAnswer> answers;
    model.in_between(batch, &answers);
    EXPECT_EQ(answers.size(), 1u);
    return answers.at(0).poses;
  };
  const std::vector<Pose> feet = run(FootIkMode::kFeet);
  const std::vector<Pose> output_toes = run(FootIkMode::kOutputToes);
  const std::vector<Pose> toes = run(FootIkMode::kToes);
  ASSERT_EQ(feet.size(), static_cast<size_t>(kLength));
  RuntimeModel runtime;
  std::string error;
  ASSERT_TRUE(read_model(kModel, &runtime, &error)) << error;
  const Skeleton& skeleton = clip.skeleton;
  std::vector<char> leg(static_cast<size_t>(skeleton.num_joints()), 0);
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    for (int a = j; a >= 0; a = skeleton.joint(a).parent) {
      if (skeleton.joint(a).name == runtime.profile.left_hip ||
          skeleton.joint(a).name == runtime.profile.right_hip) {
        leg[static_cast<size_t>(j)] = 1;
      }
    }
  }
  ASSERT_EQ(std::count(leg.begin(), leg.end(), 1) % 2, 0);
  int legs_moved = 0, others_moved_fed_back = 0;
  for (int f = 0; f < kLength; ++f) {
    const size_t k = static_cast<size_t>(f);
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      const size_t i = static_cast<size_t>(j);
      const bool same = output_toes[k].rotations[i].coeffs() == feet[k].rotations[i].coeffs();
      if (leg[i]) {
        legs_moved += same ? 0 : 1;
      } else {
        EXPECT_TRUE(same) << skeleton.joint(j).name << " on frame " << f;
        if (toes[k].rotations[i].coeffs() != feet[k].rotations[i].coeffs()) ++others_moved_fed_back;
      }
    }
  }
  EXPECT_GT(legs_moved, kLength);  // the toes were planted
  EXPECT_GT(others_moved_fed_back, kLength);
}

TEST(ModelInBetweener, RefusesAnotherSkeleton) {
  const std::vector<EvalClip> walker =
      read_eval_clips({mib::test::fixture_path("eval/walker.bvh")}, 1);
  ModelInBetweener model(kModel, ControllerOptions{}, 1);
  InBetweenBatch batch;
  batch.skeleton = &walker[0].clip.skeleton;
  const std::span<const Pose> frames(walker[0].clip.frames);
  batch.requests.push_back({frames.first(10), &walker[0].clip.frames[40], 30, {}});
  std::vector<InBetweenAnswer> answers;
  EXPECT_THROW(model.in_between(batch, &answers), Error);
}

}  // namespace
}  // namespace mib::eval
