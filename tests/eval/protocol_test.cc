// Both protocols end to end on the walker fixture, whose motion is linear: interpolation must be
// exact and every number can be worked out by hand. Plus the input errors a user can make.
#include "mib/eval/protocol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <utility>

#include "mib/eval/baselines.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"
#include "test_support.h"

namespace mib::eval {
namespace {

std::vector<EvalClip> walker() {
  return read_eval_clips({mib::test::fixture_path("eval/walker.bvh")}, 1);
}

EvalOptions long_options(std::vector<int> lengths) {
  EvalOptions options;
  options.protocol = Protocol::kLong;
  options.lengths = std::move(lengths);
  options.profile = read_profile(mib::test::fixture_path("eval/walker_profile.json"));
  return options;
}

TEST(LongProtocol, InterpolationIsExactOnLinearMotion) {
  const std::vector<EvalClip> clips = walker();
  InterpolationBaseline interp;
  ZeroVelocityBaseline zerovel;
  const EvalResults results = evaluate(clips, clips, {&interp, &zerovel}, long_options({30}));
  ASSERT_EQ(results.methods.size(), 2u);
  EXPECT_EQ(results.protocol, "long");
  EXPECT_EQ(results.metrics,
            (std::vector<std::string>{"l2q", "l2p", "npss", "foot_skate", "foot_penetration",
                                      "joint_updates", "reach_cm", "reach_deg"}));
  const LengthScores& interp30 = results.methods[0].overall.at(30);
  // 160 frames, windows of 50 every 40: starts 0, 40, 80.
  EXPECT_EQ(interp30.windows, 3);
  EXPECT_NEAR(interp30.value("l2q"), 0.0, 1e-9);
  EXPECT_NEAR(interp30.value("l2p"), 0.0, 1e-9);
  EXPECT_NEAR(interp30.value("npss"), 0.0, 1e-9);
  EXPECT_NEAR(interp30.value("joint_updates"), 0.0, 1e-6);
  // The feet glide with the body at 1 cm per frame, in the truth and the interpolation alike.
  EXPECT_NEAR(interp30.value("foot_skate"), 1.0, 1e-6);
  EXPECT_NEAR(interp30.value("foot_skate_ground_truth"), 1.0, 1e-6);
  // They glide on the floor, never below it.
  EXPECT_NEAR(interp30.value("foot_penetration"), 0.0, 1e-9);
  EXPECT_NEAR(interp30.value("foot_penetration_ground_truth"), 0.0, 1e-9);
  // Interpolation arrives at the key by construction: no reach error before any correction.
  EXPECT_NEAR(interp30.value("reach_cm"), 0.0, 1e-9);
  EXPECT_NEAR(interp30.value("reach_deg"), 0.0, 1e-9);
  EXPECT_FALSE(interp30.metrics.contains("reach_cm_ground_truth"));

  const LengthScores& zerovel30 = results.methods[1].overall.at(30);
  EXPECT_GT(zerovel30.value("l2p"), 0.1);
  EXPECT_NEAR(zerovel30.value("foot_skate"), 0.0, 1e-9);  // frozen feet do not skate
  EXPECT_NEAR(zerovel30.value("reach_cm"), 31.0, 1e-6);   // it arrives at frame 9: n + 1 short
  EXPECT_NEAR(zerovel30.value("foot_skate_ground_truth"), 1.0, 1e-6);
  EXPECT_TRUE(results.methods[0].by_class.empty());  // the walker's name has no class
}

TEST(LongProtocol, WindowsGrowWithTheTransition) {
  const std::vector<EvalClip> clips = walker();
  InterpolationBaseline interp;
  const EvalResults results = evaluate(clips, clips, {&interp}, long_options({30, 100}));
  EXPECT_EQ(results.methods[0].overall.at(30).windows, 3);
  EXPECT_EQ(results.methods[0].overall.at(100).windows, 1);  // 120 frames: start 0 only
  EXPECT_EQ(results.test.windows, 4);
}

TEST(Lafan1Protocol, ScoresOnlyTheStandardMetrics) {
  const std::vector<EvalClip> clips = walker();
  InterpolationBaseline interp;
  EvalOptions options;
  const EvalResults results = evaluate(clips, clips, {&interp}, options);
  EXPECT_EQ(results.lengths, (std::vector<int>{5, 15, 30, 45}));
  EXPECT_EQ(results.metrics, (std::vector<std::string>{"l2q", "l2p", "npss"}));
  const LengthScores& scores = results.methods[0].overall.at(45);
  EXPECT_EQ(scores.windows, 3);  // 65-frame windows every 40 of 160 frames
  EXPECT_NEAR(scores.value("l2p"), 0.0, 1e-9);
  EXPECT_TRUE(std::isnan(scores.value("foot_skate")));
  EXPECT_EQ(results.train.windows, 6);  // 50 every 20: 0..100
}

TEST(Evaluate, RejectsBadInput) {
  const std::vector<EvalClip> clips = walker();
  const std::vector<EvalClip> slide =
      read_eval_clips({mib::test::fixture_path("eval/slide.bvh")}, 1);
  InterpolationBaseline interp;
  EvalOptions options;
  EXPECT_THROW(evaluate({}, clips, {&interp}, options), Error);
  EXPECT_THROW(evaluate(clips, {}, {&interp}, options), Error);
  EXPECT_THROW(evaluate(clips, clips, {}, options), Error);
  try {
    evaluate(clips, slide, {&interp}, options);
    FAIL() << "mixed skeletons accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("share one skeleton"), std::string::npos) << e.what();
  }
  options.lengths = {60};
  try {
    evaluate(clips, clips, {&interp}, options);
    FAIL() << "a 60-frame transition accepted by the lafan1 protocol";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--protocol long"), std::string::npos) << e.what();
  }
  // slide.bvh has 40 frames: too short for any training window.
  EXPECT_THROW(evaluate(slide, slide, {&interp}, EvalOptions{}), Error);
  EXPECT_THROW(parse_protocol("short"), Error);
}

// A method that answers with the wrong number of frames is an error, not a silent score.
class ShortMethod : public InBetweener {
 public:
  std::string name() const override { return "short"; }
  std::string display_name() const override { return "short"; }
  void in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) override {
    out->assign(batch.requests.size(), {});
  }
};

// Interpolation with its arrival pose changed by `alter`.
class AlteredArrival : public InBetweener {
 public:
  explicit AlteredArrival(std::function<void(Pose*)> alter) : alter_(std::move(alter)) {}
  std::string name() const override { return "altered"; }
  std::string display_name() const override { return "altered arrival"; }
  void in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) override {
    interp_.in_between(batch, out);
    for (InBetweenAnswer& answer : *out) alter_(&answer.arrival);
  }

 private:
  std::function<void(Pose*)> alter_;
  InterpolationBaseline interp_;
};

// Target reach is measured on the method's arrival pose, not on its last transition frame: a
// method that interpolates but arrives 5 cm to the side is 5 cm off.
TEST(LongProtocol, TargetReachIsTheArrivalBeforeCorrection) {
  const std::vector<EvalClip> clips = walker();
  AlteredArrival method([](Pose* arrival) { arrival->translations[0] += Vec3(0, 0, 5); });
  const EvalResults results = evaluate(clips, clips, {&method}, long_options({30}));
  const LengthScores& scores = results.methods[0].overall.at(30);
  EXPECT_NEAR(scores.value("l2p"), 0.0, 1e-9);  // the transition itself is exact
  EXPECT_NEAR(scores.value("reach_cm"), 5.0, 1e-6);
  EXPECT_NEAR(scores.value("reach_deg"), 0.0, 1e-6);
}

TEST(Evaluate, RejectsMethodsAnsweringWrongly) {
  const std::vector<EvalClip> clips = walker();
  ShortMethod method;
  EXPECT_THROW(evaluate(clips, clips, {&method}, long_options({30})), Error);
  AlteredArrival no_arrival([](Pose* arrival) { *arrival = Pose{}; });  // of no skeleton
  EXPECT_THROW(evaluate(clips, clips, {&no_arrival}, long_options({30})), Error);
}

TEST(Evaluate, ReportsProgressAndBatches) {
  const std::vector<EvalClip> clips = walker();
  InterpolationBaseline interp;
  EvalOptions options = long_options({30});
  options.batch_size = 2;
  long long last_done = 0;
  long long last_total = 0;
  const EvalResults results = evaluate(clips, clips, {&interp}, options,
                                       [&](const std::string&, long long done, long long total) {
                                         last_done = done;
                                         last_total = total;
                                       });
  EXPECT_EQ(last_done, 3);
  EXPECT_EQ(last_total, 3);
  EXPECT_NEAR(results.methods[0].overall.at(30).value("l2q"), 0.0, 1e-9);
}

}  // namespace
}  // namespace mib::eval
