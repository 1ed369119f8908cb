// The in-betweening controller with a random model of the test biped: determinism, arrival at
// keyframes, stability over a minute of random keyframes, no allocation per step, and its errors.
// The replaced global allocation functions below pair malloc with free, which GCC cannot see
// through once std::allocator inlines them.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include "mib/runtime/controller.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "mib/runtime/sequence_generator.h"
#include "runtime/controller_test_support.h"

namespace {
std::atomic<long long> g_allocations{0};
}  // namespace

void* operator new(size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace mib {
namespace {

struct Fixture {
  Fixture() : model(test::make_biped_model()) {
    sequence = test::build_sequence(test::make_swinging_walker(150, 30.0), model.profile);
    controller_skeleton_check();
  }
  void controller_skeleton_check() const { ASSERT_EQ(validate_model(model), ""); }
  RuntimeModel model;
  MotionSequence sequence;
};

bool poses_identical(const GlobalPose& a, const GlobalPose& b) {
  for (size_t j = 0; j < a.positions.size(); ++j) {
    if (a.positions[j] != b.positions[j] || a.rotations[j].coeffs() != b.rotations[j].coeffs()) {
      return false;
    }
  }
  return true;
}

bool pose_finite(const GlobalPose& p) {
  for (size_t j = 0; j < p.positions.size(); ++j) {
    if (!p.positions[j].allFinite() || !p.rotations[j].coeffs().allFinite()) return false;
  }
  return true;
}

TEST(InBetweeningController, SameInputsGiveBitIdenticalMotion) {
  const Fixture f;
  InBetweeningController a(f.model), b(f.model);
  std::string error;
  const KeyPose key = key_pose_at_frame(f.sequence, f.model.bone_joints, 100);
  for (InBetweeningController* c : {&a, &b}) {
    ASSERT_TRUE(c->start(f.sequence, 40, &error)) << error;
    ASSERT_TRUE(c->set_target(key, 45, {}, &error)) << error;
  }
  while (a.has_target()) {
    a.step();
    b.step();
    ASSERT_TRUE(poses_identical(a.pose(), b.pose())) << a.frame();
  }
}

TEST(InBetweeningController, ArrivesExactlyAtTheKeyAndRecordsTheReachError) {
  const Fixture f;
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(f.sequence, 40, &error)) << error;
  KeyPose key = key_pose_at_frame(f.sequence, f.model.bone_joints, 120);
  ASSERT_TRUE(controller.set_target(key, 30, {}, &error)) << error;
  EXPECT_EQ(controller.frames_to_target(), 30);
  for (int i = 0; i < 30; ++i) controller.step();
  EXPECT_FALSE(controller.has_target());
  EXPECT_EQ(controller.frame(), 30);
  for (int j : f.model.bone_joints) {
    EXPECT_EQ(controller.pose().positions[static_cast<size_t>(j)],
              key.pose.positions[static_cast<size_t>(j)]);
    EXPECT_EQ(controller.state_pose().rotations[static_cast<size_t>(j)].coeffs(),
              key.pose.rotations[static_cast<size_t>(j)].coeffs());
  }
  EXPECT_GT(controller.last_reach_error().position_m, 0.0);
  EXPECT_TRUE(std::isfinite(controller.last_reach_error().rotation_rad));
  // Stepping without a target does nothing.
  controller.step();
  EXPECT_EQ(controller.frame(), 30);
}

TEST(InBetweeningController, StaysFiniteOverAMinuteOfRandomKeyframes) {
  const Fixture f;
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(f.sequence, 60, &error)) << error;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> frame(0, f.sequence.num_frames() - 1);
  std::uniform_int_distribution<int> length(5, 90);
  std::uniform_real_distribution<double> place(-5.0, 5.0);
  int steps = 0;
  while (steps < 60 * 30) {
    KeyPose key = key_pose_at_frame(f.sequence, f.model.bone_joints, frame(rng));
    const Vec3 shift(place(rng), 0.0, place(rng));
    for (Vec3& p : key.pose.positions) p += shift;
    key.root.position += shift;
    const std::vector<float> style = {static_cast<float>(steps % 2), 1.0f};
    ASSERT_TRUE(controller.set_target(key, length(rng), style, &error)) << error;
    while (controller.has_target()) {
      controller.step();
      ++steps;
      ASSERT_TRUE(pose_finite(controller.pose())) << steps;
      ASSERT_TRUE(controller.gate().allFinite());
    }
  }
}

TEST(InBetweeningController, StepAllocatesNothing) {
  const Fixture f;
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(f.sequence, 40, &error)) << error;
  const KeyPose key = key_pose_at_frame(f.sequence, f.model.bone_joints, 100);
  ASSERT_TRUE(controller.set_target(key, 40, {}, &error)) << error;
  controller.step();  // first-use buffers
  const long long before = g_allocations.load();
  for (int i = 0; i < 38; ++i) controller.step();
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(InBetweeningController, RejectsBadRequests) {
  const Fixture f;
  InBetweeningController controller(f.model);
  std::string error;
  EXPECT_FALSE(controller.start(f.sequence, f.sequence.num_frames(), &error));
  EXPECT_NE(error.find("outside"), std::string::npos) << error;
  SkeletonProfile fast = f.model.profile;
  fast.frame_rate = 60.0;
  const MotionSequence other = test::build_sequence(test::make_swinging_walker(40, 60.0), fast);
  EXPECT_FALSE(controller.start(other, 10, &error));
  EXPECT_NE(error.find("fps"), std::string::npos) << error;
  ASSERT_TRUE(controller.start(f.sequence, 10, &error)) << error;
  const KeyPose key = key_pose_at_frame(f.sequence, f.model.bone_joints, 50);
  EXPECT_FALSE(controller.set_target(key, 0, {}, &error));
  EXPECT_NE(error.find("at least one frame"), std::string::npos) << error;
  const std::vector<float> wrong_style = {1.0f};
  EXPECT_FALSE(controller.set_target(key, 5, wrong_style, &error));
  EXPECT_NE(error.find("style"), std::string::npos) << error;
}

TEST(SequenceGenerator, RunsEverySegmentAndChecksKeyOrder) {
  const Fixture f;
  InBetweeningController controller(f.model);
  std::vector<SequenceKey> keys(3);
  const int frames[3] = {20, 50, 51};
  for (int k = 0; k < 3; ++k) {
    keys[static_cast<size_t>(k)].pose =
        key_pose_at_frame(f.sequence, f.model.bone_joints, 60 + 20 * k);
    keys[static_cast<size_t>(k)].frame = frames[k];
  }
  GeneratedSequence out;
  std::string error;
  ASSERT_TRUE(generate_sequence(&controller, f.sequence, 30, keys, &out, &error)) << error;
  EXPECT_EQ(out.frames.size(), 52u);
  EXPECT_EQ(out.reach.size(), 3u);
  EXPECT_EQ(out.contacts.size(), 52u);
  for (const SequenceKey& key : keys) {
    const GlobalPose& pose = out.frames[static_cast<size_t>(key.frame)];
    const size_t hips = static_cast<size_t>(f.model.bone_joints[0]);
    EXPECT_EQ(pose.positions[hips], key.pose.pose.positions[hips]);
  }
  keys[2].frame = 50;
  EXPECT_FALSE(generate_sequence(&controller, f.sequence, 30, keys, &out, &error));
  EXPECT_EQ(error, "key 3 is at frame 50, which is not after key 2 (frame 50)");
  EXPECT_FALSE(generate_sequence(&controller, f.sequence, 30, {}, &out, &error));
}

}  // namespace
}  // namespace mib
