// Two-bone IK and foot locking: which sensors are feet, locking, lowering the body for a locked
// foot out of reach, letting go.
#include "mib/runtime/foot_ik.h"

#include <gtest/gtest.h>

#include <random>

#include "core/feature_test_support.h"
#include "core/test_clips.h"
#include "mib/core/character_state.h"

namespace mib {
namespace {

TEST(TwoBoneIk, ReachesReachableTargetsAndKeepsBoneLengths) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 hip(0.0, 1.0, 0.0);
    const Vec3 knee = hip + Vec3(0.05 * u(rng), -0.45, 0.1 + 0.05 * u(rng));
    const Vec3 foot = knee + Vec3(0.05 * u(rng), -0.42, -0.1);
    Quat hip_rotation = test::random_rotation(rng, 1.0);
    Quat knee_rotation = test::random_rotation(rng, 1.0);
    const Quat hip_before = hip_rotation;
    // A target within 0.2..0.8 of the leg's length from the hip.
    const Vec3 direction = Vec3(u(rng), -1.0, u(rng)).normalized();
    const Vec3 target = hip + (0.2 + 0.6 * (u(rng) + 1.0) / 2.0) * 0.87 * direction;
    const Vec3 reached =
        solve_two_bone(hip, knee, foot, target, Vec3::UnitX(), &hip_rotation, &knee_rotation);
    EXPECT_LT((reached - target).norm(), 1e-9) << trial;
    // Rigid: the rotation applied to the hip moved the knee to a point at the same distance.
    const Vec3 new_knee = hip + (hip_rotation * hip_before.conjugate()) * (knee - hip);
    EXPECT_NEAR((new_knee - hip).norm(), (knee - hip).norm(), 1e-12);
    EXPECT_NEAR((reached - new_knee).norm(), (foot - knee).norm(), 1e-9);
  }
}

TEST(TwoBoneIk, UnreachableTargetsStretchTheLegWithoutFlipping) {
  const Vec3 hip(0.0, 1.0, 0.0);
  const Vec3 knee(0.0, 0.55, 0.05);
  const Vec3 foot(0.0, 0.1, 0.0);
  Quat hip_rotation = Quat::Identity();
  Quat knee_rotation = Quat::Identity();
  const Vec3 reached = solve_two_bone(hip, knee, foot, Vec3(0.0, -5.0, 0.0), Vec3::UnitX(),
                                      &hip_rotation, &knee_rotation);
  EXPECT_TRUE(reached.allFinite());
  EXPECT_LT(reached.y(), 0.1);
  EXPECT_GT((reached - hip).norm(), 0.99 * ((knee - hip).norm() + (foot - knee).norm()));
}

struct LockFixture {
  LockFixture() : skeleton(test::make_biped()) {
    for (int j = 0; j < skeleton.num_joints(); ++j) skeleton.mutable_joint(j).offset *= 0.01;
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      if (skeleton.joint(j).end_site) *skeleton.mutable_joint(j).end_site *= 0.01;
    }
    std::string error;
    EXPECT_TRUE(resolve_contact_sensors(test::biped_feature_profile(), skeleton, &sensors, &error));
    assembler = PoseAssembler(skeleton, feature_bones(skeleton, 0));
  }
  Skeleton skeleton;
  std::vector<ContactSensor> sensors;
  PoseAssembler assembler;
};

TEST(FootLocker, FindsTheFeetAndLocksThemWhileInContact) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  ASSERT_EQ(locker.num_feet(), 2);  // hands are not feet
  EXPECT_EQ(f.skeleton.joint(f.sensors[static_cast<size_t>(locker.foot_sensor(0))].joint).name,
            "LeftFoot");
  Pose local = rest_pose(f.skeleton);
  local.translations[0] = Vec3(0.0, 0.80, 0.0);
  for (const char* side : {"Left", "Right"}) {  // knees bent a little
    local.rotations[static_cast<size_t>(f.skeleton.find(std::string(side) + "UpLeg"))] =
        quat_from_axis_angle(2, -0.3);
    local.rotations[static_cast<size_t>(f.skeleton.find(std::string(side) + "Leg"))] =
        quat_from_axis_angle(2, 0.6);
  }
  GlobalPose pose = forward_kinematics(f.skeleton, local);
  locker.reset(pose);
  const Vec3 planted = locker.sensor_position(pose, 0);
  const std::vector<float> contacts = {0.0f, 0.0f, 1.0f, 0.0f};  // left foot down
  for (int step = 1; step <= 10; ++step) {
    local.translations[0] = Vec3(0.0, 0.80, 0.01 * step);  // the body slides forward
    pose = forward_kinematics(f.skeleton, local);
    const Vec3 right_before = locker.sensor_position(pose, 1);
    locker.apply(contacts, &pose);
    EXPECT_LT((locker.sensor_position(pose, 0) - planted).norm(), 1e-9) << step;
    EXPECT_LT((locker.sensor_position(pose, 1) - right_before).norm(), 1e-12) << step;
    for (int j = 1; j < f.skeleton.num_joints(); ++j) {
      const size_t p = static_cast<size_t>(f.skeleton.joint(j).parent);
      EXPECT_NEAR((pose.positions[static_cast<size_t>(j)] - pose.positions[p]).norm(),
                  f.skeleton.joint(j).offset.norm(), 1e-9);
    }
  }
  // Released, the foot follows the body again.
  const std::vector<float> released = {0.0f, 0.0f, 0.0f, 0.0f};
  pose = forward_kinematics(f.skeleton, local);
  const Vec3 free_foot = locker.sensor_position(pose, 0);
  locker.apply(released, &pose);
  EXPECT_LT((locker.sensor_position(pose, 0) - free_foot).norm(), 1e-12);
}

TEST(FootLocker, FindsTheFeetOfASkeletonWhoseRestPoseDoesNotStand) {
  // Like Bandai Namco's skeleton: every offset along X, so the zero-rotation pose lies flat and
  // the feet are no lower than the hands.
  LockFixture f;
  for (int j = 1; j < f.skeleton.num_joints(); ++j) {
    Joint& joint = f.skeleton.mutable_joint(j);
    joint.offset = Vec3(joint.offset.norm(), 0.0, 0.0);
  }
  const FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  ASSERT_EQ(locker.num_feet(), 2);
  EXPECT_EQ(f.skeleton.joint(f.sensors[static_cast<size_t>(locker.foot_sensor(1))].joint).name,
            "RightFoot");
  EXPECT_TRUE(
      is_foot_joint(f.skeleton, test::biped_feature_profile(), f.skeleton.find("LeftFoot")));
  EXPECT_FALSE(
      is_foot_joint(f.skeleton, test::biped_feature_profile(), f.skeleton.find("LeftHand")));
  EXPECT_FALSE(is_foot_joint(f.skeleton, test::biped_feature_profile(), 0));
}

TEST(FootLocker, LowersTheBodyRatherThanDragALockedFootOutOfReach) {
  for (const double max_drop : {0.1, 0.0}) {
    LockFixture f;
    FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
    locker.max_hip_drop = max_drop;
    Pose local = rest_pose(f.skeleton);
    for (const char* side : {"Left", "Right"}) {  // knees nearly straight
      local.rotations[static_cast<size_t>(f.skeleton.find(std::string(side) + "UpLeg"))] =
          quat_from_axis_angle(2, -0.1);
      local.rotations[static_cast<size_t>(f.skeleton.find(std::string(side) + "Leg"))] =
          quat_from_axis_angle(2, 0.2);
    }
    local.translations[0] = Vec3(0.0, 0.80, 0.0);
    GlobalPose pose = forward_kinematics(f.skeleton, local);
    locker.reset(pose);
    const Vec3 planted = locker.sensor_position(pose, 0);
    const std::vector<float> contacts = {0.0f, 0.0f, 1.0f, 0.0f};  // left foot down
    double drop = 0.0;
    for (int step = 1; step <= 20; ++step) {
      // The body walks on along -X (its facing) and the left leg could no longer reach.
      local.translations[0] = Vec3(-0.012 * step, 0.80, 0.0);
      pose = forward_kinematics(f.skeleton, local);
      const Vec3 hips_before = pose.positions[0];
      locker.apply(contacts, &pose);
      drop = std::max(drop, hips_before.y() - pose.positions[0].y());
      for (int j = 1; j < f.skeleton.num_joints(); ++j) {
        const size_t p = static_cast<size_t>(f.skeleton.joint(j).parent);
        EXPECT_NEAR((pose.positions[static_cast<size_t>(j)] - pose.positions[p]).norm(),
                    f.skeleton.joint(j).offset.norm(), 1e-9);
      }
    }
    const double slid = (locker.sensor_position(pose, 0) - planted).norm();
    if (max_drop > 0.0) {
      EXPECT_GT(drop, 0.005);
      EXPECT_NEAR(locker.hip_drop(), drop, 1e-12);
      EXPECT_LT(slid, 1e-6);
    } else {
      EXPECT_EQ(drop, 0.0);
      EXPECT_GT(slid, 0.01);  // dragged along
    }
  }
}

TEST(FootLocker, LetsGoOfTargetsTooFarAway) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  Pose local = rest_pose(f.skeleton);
  GlobalPose pose = forward_kinematics(f.skeleton, local);
  locker.reset(pose);
  local.translations[0] = Vec3(0.0, 0.9, 1.5);  // a jump far beyond a stride
  pose = forward_kinematics(f.skeleton, local);
  const Vec3 foot = locker.sensor_position(pose, 0);
  const std::vector<float> contacts = {0.0f, 0.0f, 1.0f, 1.0f};
  locker.apply(contacts, &pose);
  EXPECT_LT((locker.sensor_position(pose, 0) - foot).norm(), 1e-12);
}

}  // namespace
}  // namespace mib
