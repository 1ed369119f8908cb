// The per-window metrics on hand-computed cases: quaternion and position distances, foot skate of
// a sliding foot (tests/data/eval/slide.bvh) and its depth below a floor, joint updates of a
// turning joint (spin.bvh), target reach, and which profile contacts count as feet.
#include "mib/eval/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mib/core/rotation.h"
#include "mib/eval/global_motion.h"
#include "mib/eval/position_stats.h"
#include "mib/offline/bvh.h"
#include "mib/offline/profile_io.h"
#include "test_support.h"

namespace mib::eval {
namespace {

GlobalMotion motion_of(int frames, int joints) {
  GlobalMotion motion;
  motion.num_frames = frames;
  motion.num_joints = joints;
  motion.rotations.assign(static_cast<size_t>(frames * joints), Quat::Identity());
  motion.positions.assign(static_cast<size_t>(frames * joints), Vec3::Zero());
  return motion;
}

GlobalMotion clip_motion(const Clip& clip) {
  ScoringKinematics kinematics;
  kinematics.skeleton = &clip.skeleton;
  return global_motion(kinematics, clip.frames);
}

TEST(MeanAccumulator, WeightsAndMerges) {
  MeanAccumulator a;
  EXPECT_TRUE(std::isnan(a.mean()));
  a.add(1.0);
  a.add(4.0, 2.0);
  MeanAccumulator b;
  b.add(10.0);
  a.merge(b);
  EXPECT_DOUBLE_EQ(a.mean(), (1.0 + 8.0 + 10.0) / 4.0);
}

TEST(L2q, KnownRotationDifference) {
  GlobalMotion truth = motion_of(1, 2);
  GlobalMotion predicted = motion_of(1, 2);
  predicted.rotations[0] = quat_from_axis_angle(1, degrees_to_radians(90.0));
  MeanAccumulator l2q;
  accumulate_l2q(truth, predicted, &l2q);
  // |(cos 45 - 1, 0, sin 45, 0)| = sqrt(2 - 2 cos 45) = 2 sin(22.5 degrees).
  EXPECT_NEAR(l2q.mean(), 2.0 * std::sin(degrees_to_radians(22.5)), 1e-12);
  EXPECT_EQ(l2q.weight, 1.0);
}

TEST(L2q, NoSignAlignmentAsTheReference) {
  GlobalMotion truth = motion_of(2, 1);
  GlobalMotion predicted = motion_of(2, 1);
  predicted.rotations[1].coeffs() = -predicted.rotations[1].coeffs();  // the same rotation
  MeanAccumulator l2q;
  accumulate_l2q(truth, predicted, &l2q);
  EXPECT_NEAR(l2q.mean(), (0.0 + 2.0) / 2.0, 1e-12);
}

TEST(L2p, ZScoresEachAxisByTrainingSpread) {
  GlobalMotion truth = motion_of(1, 1);
  GlobalMotion predicted = motion_of(1, 1);
  predicted.positions[0] = Vec3(2.0, 0.5, 4.0);
  PositionStats stats;
  stats.mean = {Vec3(100.0, 100.0, 100.0)};  // cancels in the difference
  stats.std = {Vec3(2.0, 1.0, 4.0)};
  MeanAccumulator l2p;
  accumulate_l2p(truth, predicted, stats, &l2p);
  EXPECT_NEAR(l2p.mean(), std::sqrt(1.0 + 0.25 + 1.0), 1e-12);
}

TEST(PositionStats, PopulationAndSampleSpread) {
  GlobalMotion motion = motion_of(2, 1);
  motion.positions[0] = Vec3(1000.0, 5.0, 0.0);
  motion.positions[1] = Vec3(1002.0, 5.0, 0.0);
  PositionStatsAccumulator accumulator(1);
  accumulator.add(motion);
  const PositionStats population = accumulator.finish();
  EXPECT_EQ(population.samples, 2);
  EXPECT_NEAR(population.mean[0].x(), 1001.0, 1e-12);
  EXPECT_NEAR(population.std[0].x(), 1.0, 1e-12);
  EXPECT_EQ(population.std[0].y(), 1.0);  // no spread: stored as 1 so z-scores stay finite
  EXPECT_NEAR(accumulator.finish(true).std[0].x(), std::sqrt(2.0), 1e-12);
}

TEST(FootSkate, SlidingFootAtKnownSpeed) {
  const Clip clip = read_bvh(mib::test::fixture_path("eval/slide.bvh"));
  FootSkateOptions options;
  options.feet = {FootPoint{1, Vec3(0.0, -5.0, 0.0), 0.0}};
  options.unit_scale = 0.01;
  options.frame_time = clip.frame_time;
  MeanAccumulator skate;
  accumulate_foot_skate(clip_motion(clip), options, &skate);
  EXPECT_EQ(skate.weight, 39.0);         // every step of 40 frames
  EXPECT_NEAR(skate.mean(), 1.0, 1e-6);  // 1 cm per frame
}

TEST(FootSkate, FootAboveThresholdDoesNotCount) {
  const Clip clip = read_bvh(mib::test::fixture_path("eval/slide.bvh"));
  FootSkateOptions options;
  options.feet = {FootPoint{1, Vec3(0.0, -5.0, 0.0), -1.6}};  // the foot is 1.6 cm above the floor
  options.frame_time = clip.frame_time;
  MeanAccumulator skate;
  accumulate_foot_skate(clip_motion(clip), options, &skate);
  EXPECT_EQ(skate.weight, 0.0);
  options.feet[0].ground_height = -1.4;  // 1.4 cm above it: counts
  accumulate_foot_skate(clip_motion(clip), options, &skate);
  EXPECT_EQ(skate.weight, 39.0);
}

TEST(FootSkate, FastVerticalMotionDoesNotCount) {
  Clip clip = read_bvh(mib::test::fixture_path("eval/slide.bvh"));
  // The foot bobs 4 cm per frame (1.2 m/s at 30 fps), below the 1 m/s limit at 3 cm (0.9 m/s).
  for (int f = 0; f < clip.num_frames(); ++f) {
    clip.frames[static_cast<size_t>(f)].translations[0].y() = 90.0 - 4.0 * (f % 2);
  }
  FootSkateOptions options;
  options.feet = {FootPoint{1, Vec3(0.0, -5.0, 0.0), 0.0}};
  options.frame_time = clip.frame_time;
  MeanAccumulator fast;
  accumulate_foot_skate(clip_motion(clip), options, &fast);
  EXPECT_EQ(fast.weight, 0.0);
  for (int f = 0; f < clip.num_frames(); ++f) {
    clip.frames[static_cast<size_t>(f)].translations[0].y() = 90.0 - 3.0 * (f % 2);
  }
  MeanAccumulator slow;
  accumulate_foot_skate(clip_motion(clip), options, &slow);
  EXPECT_EQ(slow.weight, 39.0);
  EXPECT_NEAR(slow.mean(), 1.0, 1e-6);
}

TEST(FootPenetration, DepthBelowTheFloorInCentimetres) {
  const Clip clip = read_bvh(mib::test::fixture_path("eval/slide.bvh"));
  FootSkateOptions options;
  options.feet = {FootPoint{1, Vec3(0.0, -5.0, 0.0), 2.0}};  // the floor 2 cm above the foot
  options.unit_scale = 0.01;
  MeanAccumulator depth;
  accumulate_foot_penetration(clip_motion(clip), options, &depth);
  EXPECT_EQ(depth.weight, 39.0);  // frames 1 on, as foot skate's steps
  EXPECT_NEAR(depth.mean(), 2.0, 1e-6);
  options.feet[0].ground_height = -0.5;  // the foot stands above the floor: no depth
  MeanAccumulator above;
  accumulate_foot_penetration(clip_motion(clip), options, &above);
  EXPECT_EQ(above.weight, 39.0);
  EXPECT_EQ(above.mean(), 0.0);
}

TEST(JointUpdates, JointTurningAtKnownRate) {
  const Clip clip = read_bvh(mib::test::fixture_path("eval/spin.bvh"));
  MeanAccumulator updates;
  accumulate_joint_updates(clip.frames, clip.frame_time, &updates);
  EXPECT_EQ(updates.weight, 2.0 * 39.0);
  // The hips turn 3 degrees per frame at 30 fps (90 deg/s), the foot not at all (locally).
  EXPECT_NEAR(updates.mean(), 45.0, 1e-3);  // the file's frame time is rounded to 0.033333
}

TEST(TargetReach, MeanJointErrorInCentimetresAndDegrees) {
  GlobalMotion motion = motion_of(2, 2);
  GlobalMotion target = motion_of(1, 2);
  motion.positions[motion.index(1, 0)] = Vec3(3.0, 0.0, 0.0);
  motion.positions[motion.index(1, 1)] = Vec3(0.0, 4.0, 0.0);
  motion.rotations[motion.index(1, 0)] = quat_from_axis_angle(2, degrees_to_radians(10.0));
  MeanAccumulator cm;
  MeanAccumulator deg;
  accumulate_target_reach(motion, 1, target, 0, 0.01, &cm, &deg);
  EXPECT_NEAR(cm.mean(), 3.5, 1e-12);
  EXPECT_NEAR(deg.mean(), 5.0, 1e-9);
}

TEST(FootPoints, BipedFeetAreContactsBelowTheHipsMeasuredAtTheirTip) {
  const Clip clip = read_bvh(mib::test::fixture_path("eval/walker.bvh"));
  const SkeletonProfile profile = read_profile(mib::test::fixture_path("eval/walker_profile.json"));
  const std::vector<FootPoint> feet = foot_points(profile, clip.skeleton);
  ASSERT_EQ(feet.size(), 2u);  // the Hips contact is not a foot
  EXPECT_EQ(clip.skeleton.joint(feet[0].joint).name, "LeftFoot");
  EXPECT_EQ(clip.skeleton.joint(feet[1].joint).name, "RightFoot");
  EXPECT_TRUE(feet[0].local_offset.isApprox(Vec3(0.0, -7.0, 5.0)));
}

TEST(FootPoints, FollowsTheChainToTheToe) {
  std::vector<Joint> joints(5);
  joints[0].name = "Hips";
  joints[1] = {"LeftUpLeg", 0, Vec3(10, 0, 0), std::nullopt, {}};
  joints[2] = {"LeftFoot", 1, Vec3(0, -80, 0), std::nullopt, {}};
  joints[3] = {"LeftToe", 2, Vec3(0, -8, 10), Vec3(0, 0, 3), {}};
  joints[4] = {"LeftHand", 0, Vec3(50, 0, 0), std::nullopt, {}};
  const Skeleton skeleton(joints);
  SkeletonProfile profile;
  profile.left_hip = "LeftUpLeg";
  profile.right_hip = "RightUpLeg";  // absent: only the left leg counts
  profile.contacts = {ContactBone{"LeftFoot"}, ContactBone{"LeftHand"}};
  const std::vector<FootPoint> feet = foot_points(profile, skeleton);
  ASSERT_EQ(feet.size(), 1u);
  EXPECT_EQ(feet[0].joint, 3);
  EXPECT_TRUE(feet[0].local_offset.isApprox(Vec3(0, 0, 3)));
  profile.facing = FacingMethod::kNeckHips;  // quadruped: every contact is a foot
  EXPECT_EQ(foot_points(profile, skeleton).size(), 2u);
}

}  // namespace
}  // namespace mib::eval
