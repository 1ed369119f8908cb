// End-effector IK on the test biped: which joints are effectors, reaching targets with the
// two-bone solver (exactly, partly, with a rotation), limbs kept rigid and unflipped, and the
// checks of a set of targets.
#include "mib/runtime/effector_ik.h"

#include <gtest/gtest.h>

#include "core/feature_test_support.h"
#include "core/test_clips.h"
#include "mib/core/character_state.h"

namespace mib {
namespace {

struct Fixture {
  Fixture() : skeleton(test::make_biped()), profile(test::biped_feature_profile()) {
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      skeleton.mutable_joint(j).offset *= 0.01;
      if (skeleton.joint(j).end_site) *skeleton.mutable_joint(j).end_site *= 0.01;
    }
    assembler = PoseAssembler(skeleton, feature_bones(skeleton, 0));
    solver = EffectorSolver(skeleton, profile, &assembler);
    Pose local = rest_pose(skeleton);
    local.translations[0] = Vec3(0.0, 0.85, 0.0);
    for (const char* side : {"Left", "Right"}) {  // knees bent a little
      local.rotations[static_cast<size_t>(skeleton.find(std::string(side) + "UpLeg"))] =
          quat_from_axis_angle(2, -0.3);
      local.rotations[static_cast<size_t>(skeleton.find(std::string(side) + "Leg"))] =
          quat_from_axis_angle(2, 0.6);
    }
    pose = forward_kinematics(skeleton, local);
  }
  int joint(const char* name) const { return skeleton.find(name); }
  Vec3 at(const GlobalPose& p, const char* name) const {
    return p.positions[static_cast<size_t>(joint(name))];
  }
  void expect_rigid(const GlobalPose& p) const {
    for (int j = 1; j < skeleton.num_joints(); ++j) {
      const size_t parent = static_cast<size_t>(skeleton.joint(j).parent);
      EXPECT_NEAR((p.positions[static_cast<size_t>(j)] - p.positions[parent]).norm(),
                  skeleton.joint(j).offset.norm(), 1e-9)
          << skeleton.joint(j).name;
    }
  }
  // The unit normal of the plane hip, knee and foot span, oriented by the bend.
  Vec3 bend(const GlobalPose& p, const char* hip, const char* knee, const char* foot) const {
    return (at(p, foot) - at(p, hip)).cross(at(p, knee) - at(p, hip)).normalized();
  }
  Skeleton skeleton;
  SkeletonProfile profile;
  PoseAssembler assembler;
  EffectorSolver solver;
  GlobalPose pose;
};

TEST(EffectorIk, TheEffectorsAreTheContactBonesAtTheEndOfALimb) {
  const Fixture f;
  ASSERT_EQ(f.solver.joints().size(), 4u);
  EXPECT_EQ(f.solver.names(), "LeftHand, RightHand, LeftFoot, RightFoot");
  EXPECT_TRUE(f.solver.is_effector(f.joint("LeftFoot")));
  EXPECT_FALSE(f.solver.is_effector(f.joint("Head")));
  EXPECT_FALSE(f.solver.is_effector(f.joint("Hips")));
  EXPECT_EQ(f.solver.limb_top(f.joint("LeftFoot")), f.joint("LeftUpLeg"));
  EXPECT_EQ(f.solver.limb_top(f.joint("LeftHand")), f.joint("Spine"));
  // The root bone is a contact bone of many profiles, never an effector.
  SkeletonProfile with_hips = f.profile;
  with_hips.contacts.insert(with_hips.contacts.begin(), ContactBone{"Hips"});
  EXPECT_EQ(end_effector_joints(f.skeleton, with_hips), end_effector_joints(f.skeleton, f.profile));
}

TEST(EffectorIk, ReachesTheTargetKeepsBonesAndTheBendingPlane) {
  const Fixture f;
  EffectorTarget target;
  target.joint = f.joint("LeftFoot");
  target.position = f.at(f.pose, "LeftFoot") + Vec3(0.12, 0.15, -0.05);
  const Vec3 bend_before = f.bend(f.pose, "LeftUpLeg", "LeftLeg", "LeftFoot");
  const Quat foot_rotation = f.pose.rotations[static_cast<size_t>(target.joint)];
  GlobalPose half = f.pose;
  f.solver.solve(target, 0.5, Vec3::UnitX(), &half);
  EXPECT_LT((f.at(half, "LeftFoot") - 0.5 * (f.at(f.pose, "LeftFoot") + target.position)).norm(),
            1e-9);
  GlobalPose full = f.pose;
  f.solver.solve(target, 1.0, Vec3::UnitX(), &full);
  EXPECT_LT((f.at(full, "LeftFoot") - target.position).norm(), 1e-9);
  f.expect_rigid(full);
  EXPECT_GT(f.bend(full, "LeftUpLeg", "LeftLeg", "LeftFoot").dot(bend_before), 0.99);
  // The foot keeps its world rotation; nothing outside the limb moves.
  EXPECT_LT(quat_angle_between(full.rotations[static_cast<size_t>(target.joint)], foot_rotation),
            1e-12);
  for (const char* other : {"Hips", "RightFoot", "LeftHand", "Head", "LeftUpLeg"}) {
    EXPECT_EQ(f.at(full, other), f.at(f.pose, other)) << other;
  }
}

TEST(EffectorIk, MatchesATargetRotation) {
  const Fixture f;
  EffectorTarget target;
  target.joint = f.joint("RightFoot");
  target.position = f.at(f.pose, "RightFoot") + Vec3(-0.1, 0.05, 0.0);
  target.match_rotation = true;
  target.rotation = quat_from_axis_angle(2, 0.4);
  GlobalPose pose = f.pose;
  f.solver.solve(target, 1.0, Vec3::UnitX(), &pose);
  EXPECT_LT((f.at(pose, "RightFoot") - target.position).norm(), 1e-9);
  EXPECT_LT(quat_angle_between(pose.rotations[static_cast<size_t>(target.joint)], target.rotation),
            1e-9);
  f.expect_rigid(pose);
}

TEST(EffectorIk, AStraightLimbBendsTheNaturalWay) {
  Fixture f;
  // Rest legs hang (nearly) straight; pull the foot up toward the hip: the knee must come forward
  // (the facing), not go backward.
  f.pose = forward_kinematics(f.skeleton, rest_pose(f.skeleton));
  EffectorTarget target;
  target.joint = f.joint("LeftFoot");
  target.position = f.at(f.pose, "LeftFoot") + Vec3(0.0, 0.3, 0.0);
  const Vec3 forward = -Vec3::UnitX();  // the rest pose faces -X
  GlobalPose pose = f.pose;
  f.solver.solve(target, 1.0, forward, &pose);
  EXPECT_LT((f.at(pose, "LeftFoot") - target.position).norm(), 1e-9);
  const Vec3 knee = f.at(pose, "LeftLeg") - f.at(pose, "LeftUpLeg");
  EXPECT_GT(knee.dot(forward), 0.05);
}

TEST(EffectorIk, ShortfallSaysHowFarOutOfReach) {
  const Fixture f;
  EffectorTarget target;
  target.joint = f.joint("LeftFoot");
  const Vec3 hip = f.at(f.pose, "LeftUpLeg");
  target.position = hip + Vec3(0.0, -2.0, 0.0);
  Vec3 direction;
  const double leg = f.skeleton.joint(f.joint("LeftLeg")).offset.norm() +
                     f.skeleton.joint(f.joint("LeftFoot")).offset.norm();
  EXPECT_NEAR(f.solver.shortfall(target, f.pose, &direction), 2.0 - 0.999 * leg, 1e-9);
  EXPECT_LT((direction - Vec3(0.0, -1.0, 0.0)).norm(), 1e-12);
  target.position = f.at(f.pose, "LeftFoot");
  EXPECT_EQ(f.solver.shortfall(target, f.pose), 0.0);
}

TEST(EffectorIk, ChecksTargets) {
  const Fixture f;
  std::string error;
  EffectorTarget left_foot{f.joint("LeftFoot"), Vec3(0.1, 0.0, 0.0)};
  EffectorTarget left_hand{f.joint("LeftHand"), Vec3(0.0, 1.0, 0.2)};
  EXPECT_TRUE(f.solver.check(std::vector<EffectorTarget>{left_foot, left_hand}, &error)) << error;
  EffectorTarget head{f.joint("Head"), Vec3::Zero()};
  EXPECT_FALSE(f.solver.check(std::vector<EffectorTarget>{head}, &error));
  EXPECT_EQ(error,
            "joint 2 (Head) is not an end effector of the model (its end effectors: LeftHand, "
            "RightHand, LeftFoot, RightFoot)");
  EXPECT_FALSE(f.solver.check(std::vector<EffectorTarget>{left_foot, left_foot}, &error));
  EXPECT_EQ(error, "effector LeftFoot is given twice");
  EffectorTarget bad = left_foot;
  bad.position.y() = std::nan("");
  EXPECT_FALSE(f.solver.check(std::vector<EffectorTarget>{bad}, &error));
  EXPECT_EQ(error, "the target of effector LeftFoot is not finite");
  bad = left_foot;
  bad.match_rotation = true;
  bad.rotation = Quat(2.0, 0.0, 0.0, 0.0);
  EXPECT_FALSE(f.solver.check(std::vector<EffectorTarget>{bad}, &error));
  EXPECT_EQ(error, "the target rotation of effector LeftFoot is not a unit quaternion");
  // The biped's one-bone arms both hang from the spine: turning one arm's limb moves the other.
  EffectorTarget right_hand{f.joint("RightHand"), Vec3(0.0, 1.0, -0.2)};
  EXPECT_FALSE(f.solver.check(std::vector<EffectorTarget>{left_hand, right_hand}, &error));
  EXPECT_NE(error.find("cannot both be constrained"), std::string::npos) << error;
  EXPECT_FALSE(f.solver.check(std::vector<EffectorTarget>{{-3, Vec3::Zero()}}, &error));
  EXPECT_NE(error.find("joint -3 is not an end effector"), std::string::npos) << error;
}

}  // namespace
}  // namespace mib
