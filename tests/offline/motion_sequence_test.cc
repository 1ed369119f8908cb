// MotionSequence on real data: units, roots, contacts and mirroring of walking clips.
#include "mib/core/motion_sequence.h"

#include <gtest/gtest.h>

#include "mib/offline/bvh.h"
#include "mib/offline/profile_io.h"
#include "test_support.h"

namespace mib {
namespace {

SkeletonProfile shipped_profile(const std::string& name) {
  return read_profile(std::string(MIB_SOURCE_DIR) + "/profiles/" + name + ".json");
}

MotionSequence build(const Clip& clip, const SkeletonProfile& profile, bool mirrored) {
  MotionSequence sequence;
  std::string error;
  MotionSequenceOptions options;
  options.mirrored = mirrored;
  EXPECT_TRUE(build_motion_sequence(clip, profile, options, &sequence, &error)) << error;
  return sequence;
}

// Fraction of frames on which each sensor is in contact.
std::vector<double> contact_rates(const MotionSequence& sequence) {
  std::vector<double> rates(sequence.sensors.size(), 0.0);
  for (const auto& frame : sequence.contacts) {
    for (size_t s = 0; s < frame.size(); ++s)
      rates[s] += frame[s] / static_cast<double>(sequence.num_frames());
  }
  return rates;
}

TEST(MotionSequence, BandaiWalkHasMetricRootsAndAlternatingFeet) {
  MIB_REQUIRE_DATA("bandai-namco/dataset-2/data/dataset-2_walk_normal_001.bvh");
  const Clip clip =
      read_bvh(test::data_path("bandai-namco/dataset-2/data/dataset-2_walk_normal_001.bvh"));
  const SkeletonProfile profile = shipped_profile("bandai-namco");
  const MotionSequence sequence = build(clip, profile, false);
  ASSERT_EQ(sequence.num_frames(), clip.num_frames());
  EXPECT_NEAR(sequence.fps(), 30.0, 1e-3);
  // Hips about a metre above the ground; the root on the ground below them.
  const int hips = sequence.root_bones.hips;
  EXPECT_GT(sequence.poses[100].positions[hips].y(), 0.7);
  EXPECT_LT(sequence.poses[100].positions[hips].y(), 1.2);
  EXPECT_EQ(sequence.roots.roots[100].position.y(), 0.0);
  // Walking speed in the middle of the clip: about 0.5 to 2 m/s, mostly along the facing.
  const Vec3 velocity = sequence.roots.velocities[120];
  EXPECT_GT(velocity.norm(), 0.5);
  EXPECT_LT(velocity.norm(), 2.0);
  EXPECT_GT(velocity.normalized().dot(sequence.roots.roots[120].forward()), 0.8);
  // Feet are in contact a good part of the time, the hips and hands never.
  const std::vector<double> rates = contact_rates(sequence);
  ASSERT_EQ(rates.size(), 5u);
  for (const int s : {0, 1, 2}) EXPECT_EQ(rates[s], 0.0) << profile.contacts[s].bone;
  for (const int s : {3, 4}) {
    EXPECT_GT(rates[s], 0.3) << profile.contacts[s].bone;
    EXPECT_LT(rates[s], 0.95) << profile.contacts[s].bone;
  }
}

TEST(MotionSequence, MirroringSwapsFeetContactsOnRealData) {
  MIB_REQUIRE_DATA("lafan1/full/walk4_subject1.bvh");
  Clip clip = read_bvh(test::data_path("lafan1/full/walk4_subject1.bvh"));
  clip.frames.resize(600);
  const SkeletonProfile profile = shipped_profile("lafan1");
  const MotionSequence original = build(clip, profile, false);
  const MotionSequence mirrored = build(clip, profile, true);
  ASSERT_EQ(mirrored.num_frames(), original.num_frames());
  int agree = 0;
  for (int f = 0; f < original.num_frames(); ++f) {
    agree += mirrored.contacts[f][3] == original.contacts[f][4];
    agree += mirrored.contacts[f][4] == original.contacts[f][3];
    // The mirrored root keeps the speed; the hips height is unchanged.
    EXPECT_NEAR(mirrored.roots.velocities[f].norm(), original.roots.velocities[f].norm(), 1e-6);
  }
  // Exact up to the rig's tiny left/right asymmetry (bone lengths differ by ~1e-5 cm).
  EXPECT_GE(agree, 2 * original.num_frames() - 2);
}

TEST(MotionSequence, RootRelativeVelocitiesAreFiniteAndYawInvariant) {
  MIB_REQUIRE_DATA("lafan1/full/walk4_subject1.bvh");
  Clip clip = read_bvh(test::data_path("lafan1/full/walk4_subject1.bvh"));
  clip.frames.resize(200);
  const SkeletonProfile profile = shipped_profile("lafan1");
  const Eigen::MatrixXf velocities = root_relative_joint_velocities(build(clip, profile, false));
  ASSERT_EQ(velocities.rows(), 200);
  ASSERT_EQ(velocities.cols(), 3 * clip.skeleton.num_joints());
  EXPECT_TRUE(velocities.allFinite());
  // Turning the whole clip about the vertical axis leaves root-relative velocities unchanged.
  Clip turned = clip;
  for (Pose& pose : turned.frames) {
    pose.rotations[0] = quat_from_yaw(1.0) * pose.rotations[0];
    pose.translations[0] = quat_from_yaw(1.0) * pose.translations[0];
  }
  const Eigen::MatrixXf turned_velocities =
      root_relative_joint_velocities(build(turned, profile, false));
  EXPECT_LT((turned_velocities - velocities).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(MotionSequence, RejectsEmptyClipsAndMismatchedProfiles) {
  MotionSequence sequence;
  std::string error;
  Clip empty;
  Joint root;
  root.name = "Hips";
  empty.skeleton = Skeleton({root});
  EXPECT_FALSE(build_motion_sequence(empty, SkeletonProfile{}, {}, &sequence, &error));
  EXPECT_EQ(error, "the clip has no frames");
  empty.frames.push_back(rest_pose(empty.skeleton));
  SkeletonProfile profile;
  profile.root_bone = "Pelvis";
  EXPECT_FALSE(build_motion_sequence(empty, profile, {}, &sequence, &error));
  EXPECT_EQ(error,
            "profile field \"root_bone\" names bone \"Pelvis\", which the skeleton does not have");
}

}  // namespace
}  // namespace mib
