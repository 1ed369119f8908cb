// Assembling a skeleton pose from predicted bones: exact for consistent predictions, bone lengths
// kept for inconsistent ones.
#include "mib/runtime/pose_assembly.h"

#include <gtest/gtest.h>

#include <random>

#include "core/test_clips.h"
#include "mib/core/character_state.h"

namespace mib {
namespace {

std::vector<BoneState> bones_of(const GlobalPose& pose, const std::vector<int>& joints) {
  std::vector<BoneState> bones(joints.size());
  for (size_t b = 0; b < joints.size(); ++b) {
    const size_t j = static_cast<size_t>(joints[b]);
    bones[b].position = pose.positions[j];
    bones[b].forward = pose.rotations[j] * Vec3::UnitZ();
    bones[b].up = pose.rotations[j] * Vec3::UnitY();
  }
  return bones;
}

TEST(PoseAssembler, ReproducesAConsistentPose) {
  const Skeleton skeleton = test::make_biped();
  const Clip clip = test::make_random_clip(skeleton, 5, 3);
  const std::vector<int> joints = feature_bones(skeleton, 0);
  const PoseAssembler assembler(skeleton, joints);
  for (const Pose& local : clip.frames) {
    const GlobalPose truth = forward_kinematics(skeleton, local);
    for (const bool restore : {false, true}) {
      GlobalPose pose = forward_kinematics(skeleton, rest_pose(skeleton));
      assembler.assemble(bones_of(truth, joints), restore, &pose);
      for (size_t j = 0; j < truth.positions.size(); ++j) {
        EXPECT_LT((pose.positions[j] - truth.positions[j]).norm(), 1e-9) << j;
        EXPECT_LT(quat_angle_between(pose.rotations[j], truth.rotations[j]), 1e-7) << j;
      }
    }
  }
}

TEST(PoseAssembler, KeepsBoneLengthsAndAimsBonesAtPredictedChildren) {
  const Skeleton skeleton = test::make_biped();
  const std::vector<int> joints = feature_bones(skeleton, 0);
  const PoseAssembler assembler(skeleton, joints);
  const GlobalPose truth =
      forward_kinematics(skeleton, test::make_random_clip(skeleton, 1, 5).frames[0]);
  std::vector<BoneState> bones = bones_of(truth, joints);
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 3.0);
  for (BoneState& b : bones) b.position += Vec3(noise(rng), noise(rng), noise(rng));
  GlobalPose plain = truth;
  GlobalPose restored = truth;
  assembler.assemble(bones, false, &plain);
  assembler.assemble(bones, true, &restored);
  double plain_error = 0.0;
  double restored_error = 0.0;
  for (int j = 1; j < skeleton.num_joints(); ++j) {
    const size_t p = static_cast<size_t>(skeleton.joint(j).parent);
    const size_t c = static_cast<size_t>(j);
    EXPECT_NEAR((restored.positions[c] - restored.positions[p]).norm(),
                skeleton.joint(j).offset.norm(), 1e-9);
    EXPECT_NEAR((plain.positions[c] - plain.positions[p]).norm(), skeleton.joint(j).offset.norm(),
                1e-9);
    plain_error += (plain.positions[c] - bones[c].position).norm();
    restored_error += (restored.positions[c] - bones[c].position).norm();
  }
  // Aiming bones at their children follows the predicted positions more closely.
  EXPECT_LT(restored_error, plain_error);
}

}  // namespace
}  // namespace mib
