#include "mib/core/kinematics.h"

#include <gtest/gtest.h>

#include "core/test_clips.h"

namespace mib {
namespace {

TEST(Kinematics, RestPoseAccumulatesOffsets) {
  const Skeleton skeleton = test::make_biped();
  const GlobalPose global = forward_kinematics(skeleton, rest_pose(skeleton));
  const int foot = skeleton.find("LeftFoot");
  // Hips (0,90,0) + up leg (1,-2,10) + leg (0,-42,0.5) + foot (0,-40,0).
  EXPECT_TRUE(global.positions[foot].isApprox(Vec3(1, 6, 10.5), 1e-12));
  EXPECT_TRUE(end_site_position(skeleton, global, foot).isApprox(Vec3(13, 1, 10.5), 1e-12));
  // A joint without end site reports its own position.
  const int spine = skeleton.find("Spine");
  EXPECT_TRUE(end_site_position(skeleton, global, spine).isApprox(global.positions[spine]));
}

TEST(Kinematics, HandCheckedRotatedChain) {
  // Rotating the hips by 90 degrees about Y turns the left up-leg offset (1,-2,10) into (10,-2,-1).
  const Skeleton skeleton = test::make_biped();
  Pose pose = rest_pose(skeleton);
  pose.rotations[0] = quat_from_axis_angle(1, kPi / 2);
  const GlobalPose global = forward_kinematics(skeleton, pose);
  const int up = skeleton.find("LeftUpLeg");
  EXPECT_TRUE(global.positions[up].isApprox(Vec3(10, 88, -1), 1e-12));
  EXPECT_TRUE(global.rotations[up].isApprox(pose.rotations[0], 1e-12));
}

TEST(Kinematics, InverseOfForwardIsIdentity) {
  const Skeleton skeleton = test::make_biped();
  const Clip clip = test::make_random_clip(skeleton, 20);
  for (const Pose& pose : clip.frames) {
    const GlobalPose global = forward_kinematics(skeleton, pose);
    const Pose back = inverse_kinematics_local(skeleton, global);
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      EXPECT_NEAR(std::abs(back.rotations[j].dot(pose.rotations[j])), 1.0, 1e-12);
      EXPECT_TRUE(back.translations[j].isApprox(pose.translations[j], 1e-10));
    }
    const GlobalPose again = forward_kinematics(skeleton, back);
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      EXPECT_LT((again.positions[j] - global.positions[j]).norm(), 1e-10);
    }
  }
}

}  // namespace
}  // namespace mib
