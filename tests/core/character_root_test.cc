#include "mib/core/character_root.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/test_clips.h"
#include "mib/core/rotation.h"

namespace mib {
namespace {

SkeletonProfile biped_profile() {
  SkeletonProfile profile;
  profile.root_bone = "Hips";
  profile.left_hip = "LeftUpLeg";
  profile.right_hip = "RightUpLeg";
  profile.left_shoulder = "LeftArm";
  profile.right_shoulder = "RightArm";
  return profile;
}

RootBones biped_bones(const Skeleton& skeleton) {
  RootBones bones;
  std::string error;
  EXPECT_TRUE(resolve_root_bones(biped_profile(), skeleton, &bones, &error)) << error;
  return bones;
}

// The test biped's left side is +Z in its rest pose, so it faces -X; turning the hips by `yaw`
// turns the facing with it.
std::vector<GlobalPose> walk_on_circle(const Skeleton& skeleton, int frames, double fps,
                                       double radius, double angular_speed) {
  std::vector<GlobalPose> poses;
  for (int f = 0; f < frames; ++f) {
    const double angle = angular_speed * f / fps;
    Pose pose = rest_pose(skeleton);
    pose.rotations[0] = quat_from_yaw(angle);
    pose.translations[0] = Vec3(radius * std::sin(angle), 90.0, radius * std::cos(angle));
    poses.push_back(forward_kinematics(skeleton, pose));
  }
  return poses;
}

TEST(CharacterRoot, ResolvesBonesOrNamesTheMissingOne) {
  const Skeleton skeleton = test::make_biped();
  RootBones bones = biped_bones(skeleton);
  EXPECT_EQ(bones.hips, 0);
  SkeletonProfile profile = biped_profile();
  profile.right_shoulder = "RightShoulder";
  std::string error;
  EXPECT_FALSE(resolve_root_bones(profile, skeleton, &bones, &error));
  EXPECT_EQ(error,
            "profile field \"facing.right_shoulder\" names bone \"RightShoulder\", which the "
            "skeleton does not have");
}

TEST(CharacterRoot, RawRootIsHipsOnGroundFacingFromLeftVectors) {
  const Skeleton skeleton = test::make_biped();
  const RootBones bones = biped_bones(skeleton);
  Pose pose = rest_pose(skeleton);
  pose.translations[0] = Vec3(3, 90, -4);
  RootTransform root = raw_root(forward_kinematics(skeleton, pose), bones);
  EXPECT_TRUE(root.position.isApprox(Vec3(3, 0, -4), 1e-12));
  EXPECT_TRUE(root.forward().isApprox(-Vec3::UnitX(), 1e-12));
  pose.rotations[0] = quat_from_yaw(kPi / 2);
  root = raw_root(forward_kinematics(skeleton, pose), bones);
  EXPECT_TRUE(root.forward().isApprox(quat_from_yaw(kPi / 2) * -Vec3::UnitX(), 1e-12));
  EXPECT_TRUE(root.point_to_world(root.point_to_local(Vec3(1, 2, 3))).isApprox(Vec3(1, 2, 3)));
}

TEST(CharacterRoot, QuadrupedFacesFromHipsToNeck) {
  const Skeleton skeleton = test::make_biped();
  RootBones bones;
  bones.facing = FacingMethod::kNeckHips;
  bones.hips = 0;
  bones.neck = skeleton.find("Head");  // Head sits at +X of the spine in the test rig
  const RootTransform root = raw_root(forward_kinematics(skeleton, rest_pose(skeleton)), bones);
  EXPECT_TRUE(root.forward().isApprox(Vec3::UnitX(), 1e-12));
}

TEST(CharacterRoot, ReflectIndex) {
  EXPECT_EQ(reflect_index(-1, 5), 1);
  EXPECT_EQ(reflect_index(-4, 5), 4);
  EXPECT_EQ(reflect_index(5, 5), 3);
  EXPECT_EQ(reflect_index(8, 5), 0);
  EXPECT_EQ(reflect_index(9, 5), 1);
  EXPECT_EQ(reflect_index(-100, 1), 0);
  for (int i = -50; i < 50; ++i) {
    const int r = reflect_index(i, 7);
    EXPECT_GE(r, 0);
    EXPECT_LT(r, 7);
  }
}

TEST(CharacterRoot, StraightWalkVelocityAndTrajectory) {
  const Skeleton skeleton = test::make_biped();
  std::vector<GlobalPose> poses;
  for (int f = 0; f < 60; ++f) {
    Pose pose = rest_pose(skeleton);
    pose.translations[0] = Vec3(-1.5 * f, 90, 0);  // 1.5 units per frame along -X (its facing)
    poses.push_back(forward_kinematics(skeleton, pose));
  }
  const RootSeries series = compute_root_series(poses, biped_bones(skeleton), 30.0);
  for (int f = 0; f < 60; ++f) {
    EXPECT_TRUE(series.velocities[f].isApprox(Vec3(-45, 0, 0), 1e-9)) << f;
    EXPECT_TRUE(series.roots[f].forward().isApprox(-Vec3::UnitX(), 1e-12));
  }
  // Keys every 5 frames around frame 30; point reflection continues the line past the end.
  const Trajectory world = trajectory_window(series, 55);
  for (int k = 0; k < kTrajectoryKeys; ++k) {
    const double frame = 55 + 5.0 * (k - kTrajectoryPivot);
    EXPECT_TRUE(world[k].position.isApprox(Vec3(-1.5 * frame, 0, 0), 1e-9)) << k;
    EXPECT_TRUE(world[k].velocity.isApprox(Vec3(-45, 0, 0), 1e-9));
  }
  const Trajectory local = trajectory_to_local(world, series.roots[55]);
  // In the root frame the character walks along +Z, its own forward.
  EXPECT_TRUE(local[12].position.isApprox(Vec3(0, 0, 45), 1e-9));
  EXPECT_TRUE(local[0].direction.isApprox(Vec3::UnitZ(), 1e-12));
  EXPECT_TRUE(local[3].velocity.isApprox(Vec3(0, 0, 45), 1e-9));
}

TEST(CharacterRoot, FractionalKeyTimesInterpolate) {
  // At 25 fps the keys fall between frames: positions interpolate linearly.
  const Skeleton skeleton = test::make_biped();
  std::vector<GlobalPose> poses;
  for (int f = 0; f < 80; ++f) {
    Pose pose = rest_pose(skeleton);
    pose.translations[0] = Vec3(0, 90, 2.0 * f);
    poses.push_back(forward_kinematics(skeleton, pose));
  }
  const RootSeries series = compute_root_series(poses, biped_bones(skeleton), 25.0);
  const Trajectory world = trajectory_window(series, 40);
  EXPECT_NEAR(world[7].position.z(), 2.0 * (40 + 25.0 / 6.0), 1e-9);
}

TEST(CharacterRoot, SmoothingFollowsSteadyTurnsAndIsDeterministic) {
  const Skeleton skeleton = test::make_biped();
  const auto poses = walk_on_circle(skeleton, 90, 30.0, 200.0, 0.8);
  const RootBones bones = biped_bones(skeleton);
  const RootSeries smooth = compute_root_series(poses, bones, 30.0);
  const RootSeries raw = compute_root_series(poses, bones, 30.0, {.enabled = false});
  // A steady turn is symmetric in the window, so smoothing keeps the facing (inside the clip).
  for (int f = 30; f < 60; ++f) {
    EXPECT_LT(quat_angle_between(smooth.roots[f].rotation, raw.roots[f].rotation), 1e-3) << f;
  }
  const RootSeries again = compute_root_series(poses, bones, 30.0);
  for (int f = 0; f < 90; ++f) {
    EXPECT_EQ(again.roots[f].rotation.coeffs(), smooth.roots[f].rotation.coeffs());
  }
}

TEST(CharacterRoot, SmoothingRemovesJitter) {
  const Skeleton skeleton = test::make_biped();
  std::vector<GlobalPose> poses;
  for (int f = 0; f < 61; ++f) {
    Pose pose = rest_pose(skeleton);
    // Sway +-0.1 rad around facing -X (yaw -pi/2 in the root's convention of +Z forward).
    pose.rotations[0] = quat_from_yaw((f % 2 == 0 ? 1 : -1) * 0.1);
    pose.translations[0] = Vec3(-f, 90, 0);
    poses.push_back(forward_kinematics(skeleton, pose));
  }
  const RootSeries smooth = compute_root_series(poses, biped_bones(skeleton), 30.0);
  for (int f = 0; f < 61; ++f) {
    EXPECT_LT(quat_angle_between(smooth.roots[f].rotation, quat_from_yaw(-kPi / 2)), 0.01) << f;
  }
}

}  // namespace
}  // namespace mib
