// The crowd stepper: its characters move like the same controllers stepped one by one, with one
// thread or several, float32, 16-bit or int8 weights, with and without expert skipping.
#include "mib/runtime/crowd.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "runtime/controller_test_support.h"

namespace mib {
namespace {

double largest_difference(const GlobalPose& a, const GlobalPose& b) {
  double worst = 0.0;
  for (size_t j = 0; j < a.positions.size(); ++j) {
    worst = std::max(worst, (a.positions[j] - b.positions[j]).cwiseAbs().maxCoeff());
  }
  return worst;
}

// Character i starts at a different context frame and aims at a different key.
void start_character(InBetweeningController& c, const MotionSequence& sequence, int i) {
  std::string error;
  ASSERT_TRUE(c.start(sequence, 35 + 3 * i, &error)) << error;
  const KeyPose key = key_pose_at_frame(sequence, c.bone_joints(), 90 + 5 * i);
  ASSERT_TRUE(c.set_target(key, 20 + 4 * i, {}, &error)) << error;
}

TEST(Crowd, MovesLikeControllersSteppedOneByOne) {
  const RuntimeModel model = test::make_biped_model(5, 4);
  const MotionSequence sequence =
      test::build_sequence(test::make_swinging_walker(150, 30.0), model.profile);
  constexpr int kCharacters = 7;
  for (const MoeOptions& network :
       {MoeOptions{}, MoeOptions{.skip_gate_below = 0.2f},
        MoeOptions{.skip_gate_below = 0.2f, .weights = WeightPrecision::kFloat16},
        MoeOptions{.weights = WeightPrecision::kBFloat16, .simd = false},
        MoeOptions{.skip_gate_below = 0.2f, .weights = WeightPrecision::kInt8}}) {
    for (int threads : {1, 3}) {
      CrowdOptions options;
      options.controller.network = network;
      options.threads = threads;
      Crowd crowd(model, kCharacters, options);
      EXPECT_EQ(crowd.size(), kCharacters);
      EXPECT_EQ(crowd.threads(), threads);
      std::vector<std::unique_ptr<InBetweeningController>> alone;
      for (int i = 0; i < kCharacters; ++i) {
        alone.push_back(std::make_unique<InBetweeningController>(model, options.controller));
        start_character(*alone.back(), sequence, i);
        start_character(crowd.character(i), sequence, i);
      }
      // The last character waits: it has no target.
      std::string error;
      ASSERT_TRUE(crowd.character(kCharacters - 1).start(sequence, 40, &error)) << error;
      ASSERT_TRUE(alone.back()->start(sequence, 40, &error)) << error;
      int steps = 0;
      double worst = 0.0;
      for (;;) {
        int expected = 0;
        for (auto& c : alone) {
          if (c->has_target()) ++expected;
          c->step();
        }
        const int stepped = crowd.step();
        ASSERT_EQ(stepped, expected);
        if (stepped == 0) break;
        ++steps;
        for (int i = 0; i < kCharacters; ++i) {
          ASSERT_EQ(crowd.character(i).frame(), alone[static_cast<size_t>(i)]->frame());
          worst = std::max(worst, largest_difference(crowd.character(i).pose(),
                                                     alone[static_cast<size_t>(i)]->pose()));
        }
      }
      EXPECT_EQ(steps, 20 + 4 * (kCharacters - 2));
      EXPECT_LT(worst, 1e-5) << "threads " << threads << " skip " << network.skip_gate_below;
      std::printf("[ info ] %s, %d threads: largest position difference %.3g m\n",
                  precision_name(network.weights), threads, worst);
    }
  }
}

TEST(Crowd, EmptyAndTinyCrowds) {
  const RuntimeModel model = test::make_biped_model(6, 2);
  Crowd empty(model, 0, CrowdOptions{.controller = {}, .threads = 4});
  EXPECT_EQ(empty.size(), 0);
  EXPECT_EQ(empty.step(), 0);
  Crowd two(model, 2, CrowdOptions{.controller = {}, .threads = 8});
  EXPECT_EQ(two.threads(), 2);
  EXPECT_EQ(two.step(), 0);  // nobody has a target yet
}

}  // namespace
}  // namespace mib
