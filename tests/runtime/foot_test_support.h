// The biped of the foot IK tests in metres, its contact sensors and pose assembler, a pose
// standing on bent knees, and a check of a pose's bone lengths.
#ifndef MIB_TESTS_RUNTIME_FOOT_TEST_SUPPORT_H_
#define MIB_TESTS_RUNTIME_FOOT_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/feature_test_support.h"
#include "core/test_clips.h"
#include "mib/core/character_state.h"
#include "mib/core/contacts.h"
#include "mib/core/kinematics.h"
#include "mib/core/rotation.h"
#include "mib/runtime/pose_assembly.h"

namespace mib {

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

// The biped on bent knees, its hips `height` up and `forward` along Z, the left foot turned by
// `left_foot_yaw` about the vertical.
inline GlobalPose bent_knees_pose(const LockFixture& f, double forward, double height = 0.80,
                                  double left_foot_yaw = 0.0) {
  Pose local = rest_pose(f.skeleton);
  local.translations[0] = Vec3(0.0, height, forward);
  for (const char* side : {"Left", "Right"}) {
    local.rotations[static_cast<size_t>(f.skeleton.find(std::string(side) + "UpLeg"))] =
        quat_from_axis_angle(2, -0.3);
    local.rotations[static_cast<size_t>(f.skeleton.find(std::string(side) + "Leg"))] =
        quat_from_axis_angle(2, 0.6);
  }
  local.rotations[static_cast<size_t>(f.skeleton.find("LeftFoot"))] =
      quat_from_axis_angle(1, left_foot_yaw);
  return forward_kinematics(f.skeleton, local);
}

// Every bone of `pose` (frame `frame` of a motion) has the length of its skeleton's offset.
inline void expect_bone_lengths(const Skeleton& skeleton, const GlobalPose& pose, int frame) {
  for (int j = 1; j < skeleton.num_joints(); ++j) {
    const size_t p = static_cast<size_t>(skeleton.joint(j).parent);
    EXPECT_NEAR((pose.positions[static_cast<size_t>(j)] - pose.positions[p]).norm(),
                skeleton.joint(j).offset.norm(), 1e-9)
        << skeleton.joint(j).name << " on frame " << frame;
  }
}

}  // namespace mib

#endif  // MIB_TESTS_RUNTIME_FOOT_TEST_SUPPORT_H_
