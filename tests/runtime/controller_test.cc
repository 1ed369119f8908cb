// The in-betweening controller with a random model of the test biped: determinism, arrival at
// keyframes, stability over a minute of random keyframes, no allocation per step, and its errors;
// partial keys (pinned root bone and feet, hands at points) met within a millimetre, eased in,
// without knee flips, and their errors.
// The replaced global allocation functions below pair malloc with free, which GCC cannot see
// through once std::allocator inlines them.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include "mib/runtime/controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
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

// Steps `controller` to a key 60 frames on; false at the first non-finite pose. `max_step` gets
// the longest root step (metres) of the state.
bool run_to_key(const Fixture& f, InBetweeningController* controller, double* max_step) {
  std::string error;
  EXPECT_TRUE(controller->start(f.sequence, 40, &error)) << error;
  const KeyPose key = key_pose_at_frame(f.sequence, f.model.bone_joints, 100);
  EXPECT_TRUE(controller->set_target(key, 60, {}, &error)) << error;
  *max_step = 0.0;
  while (controller->frames_to_target() > 1) {  // the last step sets the state to the key
    const Vec3 before = controller->root().position;
    controller->step();
    if (!pose_finite(controller->pose())) return false;
    *max_step = std::max(*max_step, (controller->root().position - before).norm());
  }
  controller->step();
  return pose_finite(controller->pose());
}

TEST(InBetweeningController, ReplacesTheOutputsOfADivergingModelAndCountsThem) {
  const Fixture f;
  double max_step = 0.0;
  InBetweeningController healthy(f.model);
  ASSERT_TRUE(run_to_key(f, &healthy, &max_step));
  EXPECT_EQ(healthy.diverged_frames(), 0);
  // Outputs blown up (a model diverging far from its training data), or not numbers at all.
  RuntimeModel exploding = f.model;
  exploding.weights.output_std *= 1e25f;
  RuntimeModel broken = f.model;
  broken.weights.main[2].experts[0].bias[0] = std::numeric_limits<float>::quiet_NaN();
  for (const RuntimeModel* model : {&exploding, &broken}) {
    InBetweeningController controller(*model);
    ASSERT_TRUE(run_to_key(f, &controller, &max_step));
    EXPECT_EQ(controller.diverged_frames(), 60);
    EXPECT_LT(max_step, kMaxSaneSpeed / f.model.profile.frame_rate);
    // A new start counts afresh.
    std::string error;
    ASSERT_TRUE(controller.start(f.sequence, 40, &error)) << error;
    EXPECT_EQ(controller.diverged_frames(), 0);
  }
}

// `last` carried on one frame at the velocity it had since `earlier`, for joint `j`.
Vec3 extrapolated_position(const GlobalPose& earlier, const GlobalPose& last, size_t j) {
  return 2.0 * last.positions[j] - earlier.positions[j];
}
Quat extrapolated_rotation(const GlobalPose& earlier, const GlobalPose& last, size_t j) {
  return (last.rotations[j] * earlier.rotations[j].conjugate() * last.rotations[j]).normalized();
}

TEST(InBetweeningController, EasesFromTheMotionBeforeASegmentIntoThePrediction) {
  const Fixture f;
  ControllerOptions eased;
  eased.foot_ik = false;
  ControllerOptions popping = eased;
  popping.inertialization = 0.0;
  std::string error;
  InBetweeningController before(f.model, eased);
  ASSERT_TRUE(before.start(f.sequence, 39, &error)) << error;
  InBetweeningController a(f.model, eased), b(f.model, popping);
  const KeyPose key = key_pose_at_frame(f.sequence, f.model.bone_joints, 100);
  for (InBetweeningController* c : {&a, &b}) {
    ASSERT_TRUE(c->start(f.sequence, 40, &error)) << error;
    ASSERT_TRUE(c->set_target(key, 20, {}, &error)) << error;
  }
  GlobalPose earlier = before.pose();
  GlobalPose last = a.pose();
  a.step();
  b.step();
  // The first frame carries the context's motion on; without easing the prediction pops.
  const size_t root = static_cast<size_t>(f.model.bone_joints[0]);
  EXPECT_LT((a.pose().positions[root] - extrapolated_position(earlier, last, root)).norm(), 1e-9);
  EXPECT_GT((b.pose().positions[root] - extrapolated_position(earlier, last, root)).norm(), 1e-3);
  for (int joint : f.model.bone_joints) {
    const size_t j = static_cast<size_t>(joint);
    EXPECT_LT(quat_angle_between(a.pose().rotations[j], extrapolated_rotation(earlier, last, j)),
              1e-6)
        << joint;
  }
  // So does the first frame after a key, from the motion that arrived there.
  while (a.frames_to_target() > 0) {
    earlier = a.pose();
    a.step();
  }
  last = a.pose();
  ASSERT_TRUE(a.set_target(key_pose_at_frame(f.sequence, f.model.bone_joints, 130), 20, {}, &error))
      << error;
  a.step();
  EXPECT_LT((a.pose().positions[root] - extrapolated_position(earlier, last, root)).norm(), 1e-9);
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

// Partial keys. The swinging walker's legs are nearly straight, which the two-bone solver keeps
// a little away from (0.1% of the leg); with bent knees a pinned foot is met exactly.
MotionSequence bent_knee_walk(const RuntimeModel& model, int frames) {
  Clip clip = test::make_swinging_walker(frames, 30.0);
  for (const char* side : {"Left", "Right"}) {
    const size_t up = static_cast<size_t>(clip.skeleton.find(std::string(side) + "UpLeg"));
    const size_t knee = static_cast<size_t>(clip.skeleton.find(std::string(side) + "Leg"));
    for (Pose& pose : clip.frames) {
      pose.rotations[up] = (pose.rotations[up] * quat_from_axis_angle(2, -0.25)).normalized();
      pose.rotations[knee] = quat_from_axis_angle(2, 0.5);
    }
  }
  return test::build_sequence(clip, model.profile);
}

size_t joint_of(const InBetweeningController& c, const char* name) {
  return static_cast<size_t>(c.skeleton().find(name));
}

void expect_plausible(const InBetweeningController& c, const GlobalPose& pose) {
  ASSERT_TRUE(pose_finite(pose));
  const int root = c.skeleton().find(c.profile().root_bone);
  for (int j = root + 1; j < c.skeleton().num_joints(); ++j) {
    const size_t parent = static_cast<size_t>(c.skeleton().joint(j).parent);
    EXPECT_NEAR((pose.positions[static_cast<size_t>(j)] - pose.positions[parent]).norm(),
                c.skeleton().joint(j).offset.norm(), 1e-9)
        << c.skeleton().joint(j).name;
  }
}

// The unit normal of the plane a limb bends in (hip, knee, foot).
Vec3 bend_normal(const GlobalPose& p, size_t top, size_t mid, size_t end) {
  return (p.positions[end] - p.positions[top])
      .cross(p.positions[mid] - p.positions[top])
      .normalized();
}

TEST(InBetweeningController, PartialKeyMeetsItsRootFootAndHandWithinAMillimetre) {
  const Fixture f;
  const MotionSequence walk = bent_knee_walk(f.model, 150);
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(walk, 40, &error)) << error;
  KeyPose key = key_pose_at_frame(walk, f.model.bone_joints, 100);
  key.partial = true;
  key.pin_root_bone = true;
  const size_t foot = joint_of(controller, "LeftFoot");
  const size_t hand = joint_of(controller, "RightHand");
  const size_t hips = joint_of(controller, "Hips");
  EffectorTarget foot_target{static_cast<int>(foot), key.pose.positions[foot], true,
                             key.pose.rotations[foot]};
  EffectorTarget hand_target{static_cast<int>(hand),
                             key.pose.positions[hand] + Vec3(0.05, 0.15, 0.1), false,
                             Quat::Identity()};
  key.effectors = {foot_target, hand_target};
  ASSERT_TRUE(controller.set_target(key, 30, {}, &error)) << error;
  std::vector<double> hand_offsets;  // how far the shown hand is moved off the predicted one
  while (controller.has_target()) {
    controller.step();
    expect_plausible(controller, controller.pose());
    if (controller.has_target()) {
      hand_offsets.push_back(
          (controller.pose().positions[hand] - controller.state_pose().positions[hand]).norm());
    }
  }
  for (const GlobalPose* pose : {&controller.pose(), &controller.state_pose()}) {
    EXPECT_LT((pose->positions[foot] - foot_target.position).norm(), 1e-3);
    EXPECT_LT(quat_angle_between(pose->rotations[foot], foot_target.rotation), 1e-6);
    EXPECT_LT((pose->positions[hand] - hand_target.position).norm(), 1e-3);
    EXPECT_LT((pose->positions[hips] - key.pose.positions[hips]).norm(), 1e-9);
    EXPECT_LT(quat_angle_between(pose->rotations[hips], key.pose.rotations[hips]), 1e-6);
  }
  const ReachError& reach = controller.last_reach_error();
  EXPECT_EQ(reach.pinned, 2);  // the root bone and the foot
  EXPECT_EQ(reach.effectors, 2);
  EXPECT_GT(reach.effector_m, 1e-3);  // the prediction alone does not get there
  EXPECT_GE(reach.effector_max_m, reach.effector_m);
  EXPECT_LT(reach.residual_m, 1e-3);
  // The correction eases in over the last quarter of the segment: nothing before it, a small
  // first step, no jump between frames.
  ASSERT_EQ(hand_offsets.size(), 29u);
  const double largest = *std::max_element(hand_offsets.begin(), hand_offsets.end());
  EXPECT_GT(largest, 0.0);
  for (size_t i = 0; i < hand_offsets.size(); ++i) {
    const int left = 29 - static_cast<int>(i);
    if (left >= 8) {
      EXPECT_LT(hand_offsets[i], 1e-12) << i;
    }
    if (i > 0) {
      EXPECT_LT(hand_offsets[i] - hand_offsets[i - 1], 0.5 * largest) << i;
    }
  }
  EXPECT_LT(hand_offsets[29 - 7], 0.1 * largest);
}

TEST(InBetweeningController, PinsTheFootOfAStraightLeg) {
  // The swinging walker's legs are straight to 0.002%: beyond what the solver stretches a limb
  // to (99.9%), so the foot is met to within 0.1% of the leg (0.8 mm) rather than exactly.
  const Fixture f;
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(f.sequence, 40, &error)) << error;
  KeyPose key = key_pose_at_frame(f.sequence, f.model.bone_joints, 100);
  key.partial = true;
  key.pin_root_bone = true;
  const size_t foot = joint_of(controller, "RightFoot");
  key.effectors = {
      {static_cast<int>(foot), key.pose.positions[foot], true, key.pose.rotations[foot]}};
  ASSERT_TRUE(controller.set_target(key, 30, {}, &error)) << error;
  while (controller.has_target()) controller.step();
  EXPECT_LT((controller.pose().positions[foot] - key.pose.positions[foot]).norm(), 1e-3);
  EXPECT_LT(controller.last_reach_error().residual_m, 1e-3);
}

TEST(InBetweeningController, PartialKeyWithoutAPoseTakesTheCharactersOwn) {
  const Fixture f;
  const MotionSequence walk = bent_knee_walk(f.model, 150);
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(walk, 40, &error)) << error;
  const size_t foot = joint_of(controller, "RightFoot");
  KeyPose key;
  key.partial = true;
  key.root = controller.root();
  key.root.position += 1.2 * key.root.forward();
  // Where the right foot is now, moved with the root, a little higher and to the side.
  EffectorTarget target;
  target.joint = static_cast<int>(foot);
  target.position =
      controller.state_pose().positions[foot] + 1.2 * key.root.forward() + Vec3(0.0, 0.1, 0.0);
  key.effectors = {target};
  ASSERT_TRUE(controller.set_target(key, 40, {}, &error)) << error;
  while (controller.has_target()) {
    controller.step();
    expect_plausible(controller, controller.pose());
  }
  EXPECT_LT((controller.pose().positions[foot] - target.position).norm(), 1e-3);
  EXPECT_EQ(controller.last_reach_error().pinned, 0);
  EXPECT_EQ(controller.last_reach_error().effectors, 1);
  EXPECT_LT(controller.last_reach_error().residual_m, 1e-3);
}

TEST(InBetweeningController, KneesDoNotFlipWhileTheCorrectionBlendsIn) {
  const Fixture f;
  const MotionSequence walk = bent_knee_walk(f.model, 150);
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(walk, 40, &error)) << error;
  KeyPose key = key_pose_at_frame(walk, f.model.bone_joints, 90);
  key.partial = true;
  const size_t foot = joint_of(controller, "LeftFoot");
  const size_t knee = joint_of(controller, "LeftLeg");
  const size_t hip = joint_of(controller, "LeftUpLeg");
  EffectorTarget target{static_cast<int>(foot), key.pose.positions[foot] + Vec3(0.1, 0.12, 0.05),
                        false, Quat::Identity()};
  key.effectors = {target};
  ASSERT_TRUE(controller.set_target(key, 40, {}, &error)) << error;
  Vec3 previous = bend_normal(controller.pose(), hip, knee, foot);
  while (controller.has_target()) {
    controller.step();
    const Vec3 shown = bend_normal(controller.pose(), hip, knee, foot);
    if (controller.has_target()) {
      EXPECT_GT(shown.dot(bend_normal(controller.state_pose(), hip, knee, foot)), 0.0)
          << controller.frame();
    }
    EXPECT_GT(shown.dot(previous), 0.5) << controller.frame();
    previous = shown;
  }
  EXPECT_LT((controller.pose().positions[foot] - target.position).norm(), 1e-3);
}

TEST(InBetweeningController, FullKeyWithAnEffectorMeetsBoth) {
  const Fixture f;
  const MotionSequence walk = bent_knee_walk(f.model, 150);
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(walk, 40, &error)) << error;
  KeyPose key = key_pose_at_frame(walk, f.model.bone_joints, 100);
  const size_t hand = joint_of(controller, "LeftHand");
  const EffectorTarget target{static_cast<int>(hand), key.pose.positions[hand] + Vec3(0, 0.2, 0),
                              false, Quat::Identity()};
  key.effectors = {target};
  ASSERT_TRUE(controller.set_target(key, 30, {}, &error)) << error;
  while (controller.has_target()) controller.step();
  EXPECT_LT((controller.pose().positions[hand] - target.position).norm(), 1e-3);
  // (The biped's hand hangs from the spine, whose turn moves the head and the other arm.)
  for (const char* name : {"Hips", "Spine", "LeftFoot", "RightFoot"}) {
    const size_t j = joint_of(controller, name);
    EXPECT_LT((controller.pose().positions[j] - key.pose.positions[j]).norm(), 1e-9) << name;
  }
  EXPECT_EQ(controller.last_reach_error().pinned, static_cast<int>(f.model.bone_joints.size()));
  EXPECT_EQ(controller.last_reach_error().effectors, 1);
  EXPECT_GT(controller.last_reach_error().effector_m, 0.0);
}

TEST(InBetweeningController, RejectsBadEffectorsAndKeepsItsTarget) {
  const Fixture f;
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(f.sequence, 40, &error)) << error;
  EffectorTarget hand{static_cast<int>(joint_of(controller, "LeftHand")), Vec3(0, 1, 0), false,
                      Quat::Identity()};
  EXPECT_FALSE(controller.set_effector(hand, &error));
  EXPECT_NE(error.find("no keyframe ahead"), std::string::npos) << error;
  const KeyPose good = key_pose_at_frame(f.sequence, f.model.bone_joints, 100);
  auto expect_rejected = [&](const KeyPose& key, const std::string& fragment) {
    EXPECT_FALSE(controller.set_target(key, 20, {}, &error)) << fragment;
    EXPECT_NE(error.find(fragment), std::string::npos) << error;
  };
  KeyPose key = good;
  key.effectors = {{static_cast<int>(joint_of(controller, "Head")), Vec3::Zero()}};
  expect_rejected(key, "is not an end effector of the model (its end effectors: LeftHand, ");
  key.effectors = {hand, hand};
  expect_rejected(key, "given twice");
  key.effectors = {hand, {static_cast<int>(joint_of(controller, "RightHand")), Vec3(0, 1, 0)}};
  expect_rejected(key, "cannot both be constrained");
  key.effectors = {{hand.joint, Vec3(0, std::nan(""), 0)}};
  expect_rejected(key, "not finite");
  key.effectors = {
      {hand.joint, good.pose.positions[static_cast<size_t>(hand.joint)] + Vec3(0.0, 3.0, 0.0)}};
  expect_rejected(key, "effector LeftHand cannot reach its target: ");
  key = good;
  key.pin_root_bone = true;
  expect_rejected(key, "pin_root_bone is for partial keys");
  key = KeyPose();
  expect_rejected(key, "the keyframe pose has 0 joints");  // a full key needs its pose
  key.partial = true;
  key.root.position = Vec3(std::nan(""), 0, 0);
  expect_rejected(key, "root is not finite");

  // A rejected effector leaves the key as it was.
  ASSERT_TRUE(controller.set_target(good, 20, {}, &error)) << error;
  EXPECT_FALSE(controller.set_effector({hand.joint, Vec3(0, 50, 0)}, &error));
  EXPECT_NE(error.find("cannot reach"), std::string::npos) << error;
  const EffectorTarget reachable{
      hand.joint, good.pose.positions[static_cast<size_t>(hand.joint)] + Vec3(0.0, 0.1, 0.0)};
  ASSERT_TRUE(controller.set_effector(reachable, &error)) << error;
  while (controller.has_target()) controller.step();
  EXPECT_LT(
      (controller.pose().positions[static_cast<size_t>(hand.joint)] - reachable.position).norm(),
      1e-3);
  EXPECT_EQ(controller.last_reach_error().effectors, 1);
}

TEST(InBetweeningController, StepAllocatesNothingTowardAPartialKey) {
  const Fixture f;
  const MotionSequence walk = bent_knee_walk(f.model, 150);
  InBetweeningController controller(f.model);
  std::string error;
  ASSERT_TRUE(controller.start(walk, 40, &error)) << error;
  KeyPose key = key_pose_at_frame(walk, f.model.bone_joints, 100);
  key.partial = true;
  key.pin_root_bone = true;
  const size_t foot = joint_of(controller, "RightFoot");
  const size_t hand = joint_of(controller, "LeftHand");
  key.effectors = {
      {static_cast<int>(foot), key.pose.positions[foot], true, key.pose.rotations[foot]},
      {static_cast<int>(hand), key.pose.positions[hand] + Vec3(0, 0.1, 0)}};
  ASSERT_TRUE(controller.set_target(key, 40, {}, &error)) << error;
  controller.step();  // first-use buffers
  const long long before = g_allocations.load();
  while (controller.has_target()) controller.step();  // the blend-in and the arrival
  EXPECT_EQ(g_allocations.load() - before, 0);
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
  EXPECT_EQ(out.failed_key, 2);
  EXPECT_FALSE(generate_sequence(&controller, f.sequence, 30, {}, &out, &error));
}

// Spreading each key's arrival error over its segment (segment at a time): the keys are still
// met on their frames, the network's motion up to the first key (and so its reach) is the same,
// and only the output frames before it differ, growing toward the key. The next segment eases
// out of the corrected frames, so it differs from there on.
TEST(SequenceGenerator, SpreadsEachKeysArrivalErrorOverItsSegment) {
  const Fixture f;
  std::vector<SequenceKey> keys(2);
  const int frames[2] = {20, 45};
  for (int k = 0; k < 2; ++k) {
    keys[static_cast<size_t>(k)].pose =
        key_pose_at_frame(f.sequence, f.model.bone_joints, 60 + 20 * k);
    keys[static_cast<size_t>(k)].frame = frames[k];
  }
  auto generate = [&](bool spread) {
    ControllerOptions options;
    options.spread_arrival_error = spread;
    InBetweeningController controller(f.model, options);
    GeneratedSequence out;
    std::string error;
    EXPECT_TRUE(generate_sequence(&controller, f.sequence, 30, keys, &out, &error)) << error;
    return out;
  };
  const GeneratedSequence blended = generate(false);
  const GeneratedSequence spread = generate(true);
  ASSERT_EQ(spread.frames.size(), blended.frames.size());
  ASSERT_EQ(spread.reach.size(), 2u);
  const size_t hips = static_cast<size_t>(f.model.bone_joints[0]);
  EXPECT_EQ(spread.reach[0].position_m, blended.reach[0].position_m);
  for (size_t k = 0; k < keys.size(); ++k) {
    const GlobalPose& pose = spread.frames[static_cast<size_t>(keys[k].frame)];
    EXPECT_EQ(pose.positions[hips], keys[k].pose.pose.positions[hips]);
  }
  // Within the first segment the two differ, growing toward the key, never by more than the
  // hips' arrival error on it (plus what the blend moved them in its last tenth).
  const double arrival_m = (blended.frames[static_cast<size_t>(frames[0] - 1)].positions[hips] -
                            keys[0].pose.pose.positions[hips])
                               .norm();
  double early = 0.0, late = 0.0;
  for (int frame = 1; frame < frames[0]; ++frame) {
    const double d = (spread.frames[static_cast<size_t>(frame)].positions[hips] -
                      blended.frames[static_cast<size_t>(frame)].positions[hips])
                         .norm();
    EXPECT_LT(d, 2.0 * arrival_m + 0.05) << frame;
    (frame < frames[0] / 2 ? early : late) += d;
  }
  EXPECT_GT(late, early);
  EXPECT_GT(late, 0.0);
}

}  // namespace
}  // namespace mib
