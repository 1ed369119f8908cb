// The shipped model as an evaluation method, on an example clip: it answers every request with
// its own motion, and its arrival pose is its prediction on the key's frame before the snap onto
// the key (what target reach measures), not the corrected output.
#include "mib/eval/model_in_betweener.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/eval/eval_clips.h"
#include "mib/eval/metrics.h"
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

// 60-frame transitions of the shipped LaFAN1 model on the validation subject's clips of the data
// root (one window every 400 frames), with each window's floor: the lowest toe tip of its context
// and key.
class Lafan1Transitions : public ::testing::Test {
 protected:
  static constexpr int kContext = 10;
  static constexpr int kLength = 60;
  static constexpr int kBlend = kLength / 10;  // the output's blend into the key (blend_in)

  void SetUp() override {
    MIB_REQUIRE_DATA("lafan1/full");
    std::vector<std::string> paths;
    for (const char* name :
         {"fallAndGetUp1", "ground1", "multipleActions1", "obstacles3", "pushAndFall1"}) {
      paths.push_back(test::data_path(std::string("lafan1/full/") + name + "_subject4.bvh"));
    }
    clips_ = read_eval_clips(paths, 2);
    RuntimeModel runtime;
    std::string error;
    ASSERT_TRUE(read_model(model_, &runtime, &error)) << error;
    feet_ = foot_points(runtime.profile, clips_[0].clip.skeleton);
    ASSERT_EQ(feet_.size(), 2u);
    batches_.resize(clips_.size());
    for (size_t c = 0; c < clips_.size(); ++c) {
      const Clip& clip = clips_[c].clip;
      const std::span<const Pose> frames(clip.frames);
      batches_[c].skeleton = &clip.skeleton;
      batches_[c].frame_time = clip.frame_time;
      for (int start = 0; start + kContext + kLength < clip.num_frames(); start += 400) {
        const Pose* key = &clip.frames[static_cast<size_t>(start + kContext + kLength)];
        batches_[c].requests.push_back(
            {frames.subspan(static_cast<size_t>(start), kContext), key, kLength, {}});
        truths_.push_back(frames.subspan(static_cast<size_t>(start + kContext), kLength));
        keys_.push_back(key);
        double floor = lowest_tip(*key);
        for (int f = start; f < start + kContext; ++f) {
          floor = std::min(floor, lowest_tip(frames[f]));
        }
        floors_.push_back(floor);
      }
    }
    ASSERT_GE(floors_.size(), 30u);
  }

  // Where each foot's tip is (foot skate's points), in LaFAN1's centimetres.
  std::vector<Vec3> tips(const Pose& pose) const {
    const GlobalPose global = forward_kinematics(clips_.at(0).clip.skeleton, pose);
    std::vector<Vec3> result;
    for (const FootPoint& foot : feet_) {
      const size_t j = static_cast<size_t>(foot.joint);
      result.push_back(global.rotations[j] * foot.local_offset + global.positions[j]);
    }
    return result;
  }
  double lowest_tip(const Pose& pose) const {
    double lowest = std::numeric_limits<double>::infinity();
    for (const Vec3& tip : tips(pose)) lowest = std::min(lowest, tip.y());
    return lowest;
  }
  // The mean of score(window, before, after) over each foot on each transition frame f in
  // [first, last) (f >= 1) of every window run with `options`: `before` is the foot's tip on
  // frame f - 1, `after` on frame f. A NaN score is not counted.
  template <class Score>
  double mean_over_tips(const ControllerOptions& options, int first, int last, Score score) const {
    const std::vector<InBetweenAnswer> answers = run(options);
    double sum = 0.0;
    int count = 0;
    for (size_t w = 0; w < answers.size(); ++w) {
      for (int f = std::max(first, 1); f < last; ++f) {
        const std::vector<Vec3> before = tips(answers[w].poses.at(static_cast<size_t>(f - 1)));
        const std::vector<Vec3> after = tips(answers[w].poses.at(static_cast<size_t>(f)));
        for (size_t foot = 0; foot < after.size(); ++foot) {
          const double value = score(w, before[foot], after[foot]);
          if (std::isnan(value)) continue;
          sum += value;
          ++count;
        }
      }
    }
    EXPECT_GT(count, 20);
    return sum / std::max(count, 1);
  }

  // Every window's answer, in the order of floors_.
  std::vector<InBetweenAnswer> run(const ControllerOptions& options) const {
    ModelInBetweener model(model_, options, 2);
    std::vector<InBetweenAnswer> answers;
    for (const InBetweenBatch& batch : batches_) {
      std::vector<InBetweenAnswer> part;
      model.in_between(batch, &part);
      answers.insert(answers.end(), part.begin(), part.end());
    }
    EXPECT_EQ(answers.size(), floors_.size());
    return answers;
  }

  const std::string model_ = std::string(MIB_SOURCE_DIR) + "/models/lafan1.mib";
  std::vector<EvalClip> clips_;
  std::vector<FootPoint> feet_;
  std::vector<InBetweenBatch> batches_;  // one per clip
  std::vector<double> floors_;
  std::vector<std::span<const Pose>> truths_;  // each window's ground truth, as floors_
  std::vector<const Pose*> keys_;              // and its key
};

// The LaFAN1 network sinks its toe tips into the floor (RESULTS.md section 0k); with the floor
// kept under them (the default) they sink far less: the mean depth below each window's floor
// over every transition frame and foot, before the output's blend into the key.
TEST_F(Lafan1Transitions, ToeTipsStayAboveTheFloor) {
  auto depth = [&](size_t w, const Vec3&, const Vec3& tip) {
    return std::max(0.0, floors_[w] - tip.y());
  };
  ControllerOptions options;
  const double kept = mean_over_tips(options, 1, kLength - kBlend - 1, depth);
  options.keep_toes_above_floor = false;
  const double sunk = mean_over_tips(options, 1, kLength - kBlend - 1, depth);
  std::printf("toe tips below the floor: %.3f cm sunk, %.3f kept\n", sunk, kept);
  EXPECT_GT(sunk, 0.2);
  EXPECT_LT(kept, 0.3 * sunk);
}

// The horizontal movement of the toe tips within 1.5 cm of their floor (as foot skate measures
// it), in centimetres per frame; NaN for a tip above that.
double low_tip_sliding(double floor, const Vec3& before, const Vec3& after) {
  if (after.y() - floor >= 1.5) return std::numeric_limits<double>::quiet_NaN();
  return std::hypot(after.x() - before.x(), after.z() - before.z());
}

// Planted over the segment (the default for callers that have the whole segment), the feet near
// the floor slide far less over the transition than as the streaming runtime locks them: here
// 0.25 against 1.24 cm/frame (0.40 before feet that stood from the start to the key stepped
// instead of sliding; RESULTS.md section 0n: foot skate -67 / -70 / -75 % at 30 / 60 / 120
// frames on the whole validation subject).
TEST_F(Lafan1Transitions, FeetPlantedOverTheSegmentSlideLess) {
  auto sliding = [&](size_t w, const Vec3& before, const Vec3& after) {
    return low_tip_sliding(floors_[w], before, after);
  };
  ControllerOptions options;
  const double planted = mean_over_tips(options, 1, kLength - 1, sliding);
  options.plant_feet_over_segment = false;
  const double streaming = mean_over_tips(options, 1, kLength - 1, sliding);
  std::printf("low toe tips: %.3f cm/frame locked frame by frame, %.3f planted over the segment\n",
              streaming, planted);
  EXPECT_LT(planted, 0.3 * streaming);
}

// Blended into the key only while in the air (the default), the feet near the floor move less
// over the blend than when every joint is blended into the key at once: a planted foot waits. (As
// the streaming runtime runs: without the segment's plants, which hold the feet in both cases.)
TEST_F(Lafan1Transitions, PlantedFeetWaitToBeBlendedIntoTheKey) {
  // Over the blend's frames (not the step onto the key): the horizontal movement of the tips
  // within 1.5 cm of their floor, in centimetres per frame.
  auto sliding = [&](size_t w, const Vec3& before, const Vec3& after) {
    return low_tip_sliding(floors_[w], before, after);
  };
  ControllerOptions options;
  options.plant_feet_over_segment = false;
  const double in_air = mean_over_tips(options, kLength - kBlend, kLength - 1, sliding);
  options.blend_feet_in_air = false;
  const double at_once = mean_over_tips(options, kLength - kBlend, kLength - 1, sliding);
  std::printf("blend: %.3f cm/frame at once, %.3f in the air\n", at_once, in_air);
  EXPECT_LT(in_air, 0.8 * at_once);
}

// Spread over the segment (mib eval --compare-arrival-spread), the arrival error no longer
// pops in over the last tenth: the joints move into the key at about their speed before it, and
// the motion is closer to the truth (mean joint distance over every transition frame).
TEST_F(Lafan1Transitions, TheArrivalErrorSpreadOverTheSegmentMovesSmoothlyIntoTheKey) {
  const Skeleton& skeleton = clips_.at(0).clip.skeleton;
  auto distance = [&](const Pose& a, const Pose& b) {
    const GlobalPose ga = forward_kinematics(skeleton, a);
    const GlobalPose gb = forward_kinematics(skeleton, b);
    double sum = 0.0;
    for (size_t j = 0; j < ga.positions.size(); ++j)
      sum += (ga.positions[j] - gb.positions[j]).norm();
    return sum / static_cast<double>(ga.positions.size());
  };
  struct Measures {
    double end_speed = 0.0;   // cm per frame over the last tenth and the step onto the key
    double before_end = 0.0;  // cm per frame over the tenth before that
    double error = 0.0;       // cm from the truth
  };
  auto measure = [&](const ControllerOptions& options) {
    const std::vector<InBetweenAnswer> answers = run(options);
    Measures m;
    size_t windows = 0;
    for (size_t w = 0; w < answers.size(); ++w) {
      std::vector<Pose> poses = answers[w].poses;
      EXPECT_EQ(poses.size(), static_cast<size_t>(kLength));
      if (poses.size() != static_cast<size_t>(kLength)) continue;
      for (int f = 0; f < kLength; ++f) {
        m.error +=
            distance(poses[static_cast<size_t>(f)], truths_[w][static_cast<size_t>(f)]) / kLength;
      }
      poses.push_back(*keys_[w]);
      for (int f = kLength - kBlend; f <= kLength; ++f) {
        m.end_speed += distance(poses[static_cast<size_t>(f)], poses[static_cast<size_t>(f - 1)]) /
                       (kBlend + 1);
      }
      for (int f = kLength - 2 * kBlend; f < kLength - kBlend; ++f) {
        m.before_end +=
            distance(poses[static_cast<size_t>(f)], poses[static_cast<size_t>(f - 1)]) / kBlend;
      }
      ++windows;
    }
    m.end_speed /= static_cast<double>(windows);
    m.before_end /= static_cast<double>(windows);
    m.error /= static_cast<double>(windows);
    return m;
  };
  ControllerOptions options;
  options.spread_arrival_error = true;
  const Measures spread = measure(options);
  const Measures blended = measure(ControllerOptions{});
  std::printf(
      "into the key: %.2f cm/frame blended (%.2f before), %.2f spread (%.2f before); "
      "from the truth %.2f cm blended, %.2f spread\n",
      blended.end_speed, blended.before_end, spread.end_speed, spread.before_end, blended.error,
      spread.error);
  EXPECT_LT(spread.end_speed, 0.85 * blended.end_speed);
  EXPECT_LT(spread.end_speed, 1.4 * spread.before_end);
  EXPECT_LT(spread.error, blended.error);
}

TEST(ModelInBetweener, NamesTheVariantsWithoutTheFloorTheFeetBlendThePlantsOrWithTheSpread) {
  ControllerOptions options;
  EXPECT_EQ(ModelInBetweener(kModel, options, 1).name(), "bandai-namco");
  options.keep_toes_above_floor = false;
  EXPECT_EQ(ModelInBetweener(kModel, options, 1).name(), "bandai-namco-no-toe-floor");
  options.blend_feet_in_air = false;
  EXPECT_EQ(ModelInBetweener(kModel, options, 1).name(), "bandai-namco-no-toe-floor-no-feet-blend");
  options = ControllerOptions{};
  options.spread_arrival_error = true;
  const ModelInBetweener spread(kModel, options, 1);
  EXPECT_EQ(spread.name(), "bandai-namco-spread");
  EXPECT_EQ(spread.display_name(), "model bandai-namco (arrival error spread over the segment)");
  EXPECT_FALSE(ModelInBetweener(kModel).options().spread_arrival_error);
  options = ControllerOptions{};
  options.plant_feet_over_segment = false;
  const ModelInBetweener streaming(kModel, options, 1);
  EXPECT_EQ(streaming.name(), "bandai-namco-no-plants");
  EXPECT_EQ(streaming.display_name(), "model bandai-namco (feet not planted over each segment)");
  EXPECT_TRUE(ModelInBetweener(kModel).options().plant_feet_over_segment);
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
