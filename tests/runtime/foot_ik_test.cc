// Two-bone IK and foot locking: which sensors are feet, locking, lowering the body for a locked
// foot out of reach, letting go, holding a planted foot's rotation, planting toe tips.
#include "mib/runtime/foot_ik.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "core/feature_test_support.h"
#include "core/test_clips.h"
#include "mib/core/character_state.h"
#include "runtime/foot_test_support.h"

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

TEST(FootLocker, FindsTheFeetAndLocksThemWhileInContact) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  locker.toe_plant_height = 0.0;    // contacts alone (the free foot's tip is near the floor too)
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

TEST(FootLocker, DragsALockThePredictionWalksAwayFromAtTheLimitWithoutAJump) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  locker.toe_plant_height = 0.0;
  locker.max_hip_drop = 0.0;
  Pose local = rest_pose(f.skeleton);
  GlobalPose pose = forward_kinematics(f.skeleton, local);
  locker.reset(pose);
  const std::vector<float> contacts = {0.0f, 0.0f, 1.0f, 0.0f};  // left foot down throughout
  const double leg = f.skeleton.joint(f.skeleton.find("LeftLeg")).offset.norm() +
                     f.skeleton.joint(f.skeleton.find("LeftFoot")).offset.norm();
  const double limit = locker.max_stretch * leg;
  Vec3 shown = locker.sensor_position(pose, 0);
  double fastest = 0.0, furthest = 0.0;
  for (int step = 1; step <= 60; ++step) {
    // The predicted body (and its left foot) slides on 2 cm a frame: 1.2 m in all.
    local.translations[0] = Vec3(0.0, 0.9, 0.02 * step);
    pose = forward_kinematics(f.skeleton, local);
    const Vec3 predicted = locker.sensor_position(pose, 0);
    locker.apply(contacts, &pose);
    const Vec3 now = locker.lock_target(0);
    fastest = std::max(fastest, (now - shown).norm());
    furthest = std::max(furthest, (now - predicted).norm());
    shown = now;
  }
  EXPECT_LT(fastest, 0.02 + 1e-9);  // never faster than the prediction moved
  EXPECT_NEAR(furthest, limit, 1e-9);
  EXPECT_GT(shown.z(), 0.5);  // dragged along
}

// The fixture's standing pose with bent knees (the body at `forward` along +Z, `height` up).
TEST(FootLocker, AContactTakesHoldOnlyOfAFootTheNetworkHasBroughtToRest) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  locker.toe_plant_height = 0.0;
  locker.max_hip_drop = 0.0;
  locker.frame_rate = 30.0;
  locker.touchdown_speed[0] = 1.0;  // m/s: 3.3 cm a frame
  locker.touchdown_speed[1] = 2.0;
  GlobalPose pose = bent_knees_pose(f, 0.0);
  locker.reset(pose);
  const double foot_z = locker.sensor_position(pose, 0).z();      // of the body's origin
  const std::vector<float> left_down = {0.0f, 0.0f, 1.0f, 0.0f};  // the left foot "down"
  // Each frame the network moves the body on by `step` from where it was fed, the
  // solved pose of the left foot: landing (fast, then slowing), standing, then pushing off.
  struct Frame {
    double step;
    double held;  // the left foot's
  };
  const Frame frames[] = {{0.08, 0.0}, {0.05, 0.5}, {0.08, 0.5}, {0.02, 1.0}, {0.08, 1.0}};
  for (size_t k = 0; k < std::size(frames); ++k) {
    const Vec3 fed = locker.sensor_position(pose, 0);
    pose = bent_knees_pose(f, fed.z() - foot_z + frames[k].step);
    const Vec3 predicted = locker.sensor_position(pose, 0);
    locker.apply(left_down, &pose);
    // A fast foot gets no more hold than it had (0.5 on the third frame); once the network has
    // brought it to rest it is held, however fast the network then moves it on.
    EXPECT_NEAR(locker.held_contact(0), frames[k].held, 1e-6) << k;
    EXPECT_LT((locker.sensor_position(pose, 0) - (fed + (1.0 - frames[k].held) * (predicted - fed)))
                  .norm(),
              1e-9)
        << k;
    EXPECT_EQ(locker.held_contact(1), 0.0f);  // no contact, no hold
  }
  // Without touchdown speeds a contact takes hold of a foot however fast it moves.
  locker.touchdown_speed[1] = 0.0;
  locker.reset(pose);
  pose = bent_knees_pose(f, locker.sensor_position(pose, 0).z() - foot_z + 0.1);
  locker.apply(left_down, &pose);
  EXPECT_EQ(locker.held_contact(0), 1.0f);
}

TEST(FootLocker, APlantedFootKeepsItsRotationWhileThePredictionTurnsIt) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  locker.toe_plant_height = 0.0;  // the rotation hold alone
  GlobalPose pose = bent_knees_pose(f, 0.0);
  locker.reset(pose);
  const int foot = f.skeleton.find("LeftFoot");
  const Quat planted = pose.rotations[static_cast<size_t>(foot)];
  const Vec3 tip = locker.toe_tip_position(pose, 0);
  const std::vector<float> contacts = {0.0f, 0.0f, 1.0f, 0.0f};  // left foot down
  for (int step = 1; step <= 5; ++step) {
    pose = bent_knees_pose(f, 0.0, 0.80, 0.1 * step);  // the prediction swivels the foot
    locker.apply(contacts, &pose);
    EXPECT_LT(quat_angle_between(pose.rotations[static_cast<size_t>(foot)], planted), 1e-9);
    EXPECT_LT((locker.toe_tip_position(pose, 0) - tip).norm(), 1e-9) << step;
  }
  // Half a contact lets the rotation follow halfway each frame; none lets it go.
  const std::vector<float> half = {0.0f, 0.0f, 0.5f, 0.0f};
  pose = bent_knees_pose(f, 0.0, 0.80, 0.4);
  locker.apply(half, &pose);
  EXPECT_NEAR(quat_angle_between(pose.rotations[static_cast<size_t>(foot)], planted), 0.2, 1e-6);
  const std::vector<float> none = {0.0f, 0.0f, 0.0f, 0.0f};
  pose = bent_knees_pose(f, 0.0, 0.80, 0.4);
  locker.apply(none, &pose);
  EXPECT_NEAR(quat_angle_between(pose.rotations[static_cast<size_t>(foot)], planted), 0.4, 1e-6);

  locker.lock_rotation = false;
  locker.reset(bent_knees_pose(f, 0.0));
  pose = bent_knees_pose(f, 0.0, 0.80, 0.3);
  locker.apply(contacts, &pose);
  EXPECT_NEAR(quat_angle_between(pose.rotations[static_cast<size_t>(foot)], planted), 0.3, 1e-9);
}

TEST(FootLocker, PlantsALowToeTipWithoutContactAndFadesItOutWhenItLifts) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  GlobalPose pose = bent_knees_pose(f, 0.0);
  locker.floor_height = locker.lowest_toe_tip(pose);
  locker.reset(pose);  // plants both tips
  const Vec3 tip = locker.toe_tip_position(pose, 0);
  const std::vector<float> no_contact = {0.0f, 0.0f, 0.0f, 0.0f};  // e.g. a heel-off
  for (int step = 1; step <= 3; ++step) {
    pose = bent_knees_pose(f, 0.01 * step);  // the body (and the predicted feet) slide on
    const double predicted_height = locker.toe_tip_position(pose, 0).y();
    locker.apply(no_contact, &pose);
    const Vec3 now = locker.toe_tip_position(pose, 0);
    EXPECT_NEAR(now.x(), tip.x(), 1e-9) << step;
    EXPECT_NEAR(now.z(), tip.z(), 1e-9) << step;
    EXPECT_NEAR(now.y(), predicted_height, 1e-9) << step;  // height is the prediction's
  }
  {  // A contact that comes back now locks the foot where it is seen: no jump.
    FootLocker held = locker;
    GlobalPose again = bent_knees_pose(f, 0.04);
    const Vec3 before = held.sensor_position(pose, 0);
    const std::vector<float> contact = {0.0f, 0.0f, 1.0f, 0.0f};
    held.apply(contact, &again);
    EXPECT_LT((held.sensor_position(again, 0) - before).norm(), 1e-9);
  }
  // The prediction lifts the foot clear of the floor: the tip is let go, and the 3 cm it was held
  // back fade out (by toe_plant_fade a frame, from the frame after it lifted) instead of jumping.
  double correction = 0.03;
  for (int step = 0; step < 4; ++step) {
    pose = bent_knees_pose(f, 0.03, 0.80 + locker.toe_plant_height + 0.01);
    const Vec3 predicted = locker.toe_tip_position(pose, 0);
    locker.apply(no_contact, &pose);
    EXPECT_NEAR((locker.toe_tip_position(pose, 0) - predicted).norm(), correction, 1e-6) << step;
    correction *= locker.toe_plant_fade;
  }
}

TEST(FootLocker, LetsAToeTipSlipThatWouldBeHeldTooFarAndHoldsNoneAtHoldZero) {
  LockFixture f;
  for (const bool slip : {true, false}) {
    FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
    GlobalPose pose = bent_knees_pose(f, 0.0);
    locker.floor_height = locker.lowest_toe_tip(pose);
    locker.reset(pose);
    const std::vector<float> no_contact = {0.0f, 0.0f, 0.0f, 0.0f};
    const std::vector<float> no_hold = {0.0f, 0.0f, 0.0f, 0.0f};
    // A step beyond max_stretch of the 0.87 m leg, or a small step with the feet let go (hold 0).
    pose = bent_knees_pose(f, slip ? 0.5 : 0.01);
    const Vec3 predicted = locker.toe_tip_position(pose, 0);
    locker.apply(no_contact, &pose, slip ? std::span<const float>() : no_hold);
    EXPECT_LT((locker.toe_tip_position(pose, 0) - predicted).norm(), 1e-12) << slip;
  }
}

TEST(FootLocker, LiftsAToeTipBelowTheFloorOntoItAndKeepsItsLockThere) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  locker.toe_plant_height = 0.0;
  const double floor = locker.lowest_toe_tip(bent_knees_pose(f, 0.0));
  locker.toe_floor = floor;
  locker.reset(bent_knees_pose(f, 0.0));
  const std::vector<float> no_contact = {0.0f, 0.0f, 0.0f, 0.0f};
  const std::vector<float> left_down = {0.0f, 0.0f, 1.0f, 0.0f};
  // The body (and with it both predicted feet) sinks 3 cm: the free feet are lifted back onto the
  // floor, not higher, keeping their rotation; the left foot, then locked, stays on it.
  for (int step = 0; step < 3; ++step) {
    GlobalPose pose = bent_knees_pose(f, 0.01 * step, 0.77);
    const Quat foot_rotation = pose.rotations[static_cast<size_t>(f.skeleton.find("LeftFoot"))];
    const Vec3 predicted = locker.toe_tip_position(pose, 1);
    ASSERT_LT(predicted.y(), floor - 0.029);
    locker.apply(step == 0 ? no_contact : left_down, &pose);
    for (int foot = 0; foot < 2; ++foot) {
      EXPECT_NEAR(locker.toe_tip_position(pose, foot).y(), floor, 1e-6) << step << foot;
    }
    EXPECT_NEAR(locker.toe_tip_position(pose, 1).x(), predicted.x(), 1e-6) << step;
    EXPECT_NEAR(locker.toe_tip_position(pose, 1).z(), predicted.z(), 1e-6) << step;
    EXPECT_TRUE(pose.rotations[static_cast<size_t>(f.skeleton.find("LeftFoot"))].isApprox(
        foot_rotation, 1e-9))
        << step;
  }
  // A tip further below the floor steps down to a lower one: from toe_floor_depth[1] it is left
  // where the prediction has it, and between the depths the lift fades out.
  for (const double sink : {0.08, 0.20}) {
    GlobalPose deep = bent_knees_pose(f, 0.02, 0.80 - sink);
    const double predicted = locker.toe_tip_position(deep, 1).y();
    ASSERT_NEAR(predicted, floor - sink, 1e-3);
    locker.apply(no_contact, &deep);
    const double lift = sink < locker.toe_floor_depth[1]
                            ? locker.toe_floor_depth[0] * (locker.toe_floor_depth[1] - sink) /
                                  (locker.toe_floor_depth[1] - locker.toe_floor_depth[0])
                            : 0.0;
    EXPECT_NEAR(locker.toe_tip_position(deep, 1).y(), predicted + lift, 1e-6) << sink;
  }
  // Feet above the floor are left where the prediction has them; without a floor, nothing lifts.
  GlobalPose high = bent_knees_pose(f, 0.02, 0.82);
  const Vec3 right_high = locker.toe_tip_position(high, 1);
  locker.apply(no_contact, &high);
  EXPECT_LT((locker.toe_tip_position(high, 1) - right_high).norm(), 1e-9);
  locker.toe_floor = -std::numeric_limits<double>::infinity();
  GlobalPose low = bent_knees_pose(f, 0.02, 0.77);
  const Vec3 right_low = locker.toe_tip_position(low, 1);
  locker.apply(no_contact, &low);
  EXPECT_LT((locker.toe_tip_position(low, 1) - right_low).norm(), 1e-9);
}

TEST(FootLocker, BlendsAFootFromOnePoseTowardAnotherKeepingTheLegWhole) {
  LockFixture f;
  FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  const GlobalPose from = bent_knees_pose(f, 0.0);
  const GlobalPose to = bent_knees_pose(f, 0.10, 0.80, 0.4);  // 10 cm on, the left foot turned
  const size_t foot = static_cast<size_t>(f.skeleton.find("LeftFoot"));
  for (const double weight : {0.0, 0.5, 1.0}) {
    GlobalPose pose = to;  // the rest of the body where `to` has it
    locker.blend_foot(0, from, to, weight, &pose);
    const Vec3 expected =
        locker.sensor_position(from, 0) +
        weight * (locker.sensor_position(to, 0) - locker.sensor_position(from, 0));
    EXPECT_LT((locker.sensor_position(pose, 0) - expected).norm(), 1e-9) << weight;
    EXPECT_TRUE(pose.rotations[foot].isApprox(
        from.rotations[foot].slerp(weight, to.rotations[foot]).normalized(), 1e-9))
        << weight;
    for (int j = 1; j < f.skeleton.num_joints(); ++j) {
      const size_t p = static_cast<size_t>(f.skeleton.joint(j).parent);
      EXPECT_NEAR((pose.positions[static_cast<size_t>(j)] - pose.positions[p]).norm(),
                  f.skeleton.joint(j).offset.norm(), 1e-9);
    }
    // The other foot is left as it was.
    EXPECT_LT((locker.sensor_position(pose, 1) - locker.sensor_position(to, 1)).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace mib
