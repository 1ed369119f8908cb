#include "mib/core/mirror.h"

#include <gtest/gtest.h>

#include "core/test_clips.h"
#include "mib/core/kinematics.h"

namespace mib {
namespace {

Skeleton skeleton_with_names(const std::vector<std::string>& names) {
  std::vector<Joint> joints;
  for (size_t i = 0; i < names.size(); ++i) {
    Joint j;
    j.name = names[i];
    j.parent = i == 0 ? -1 : 0;
    joints.push_back(j);
  }
  return Skeleton(joints);
}

std::vector<std::pair<std::string, std::string>> pairs_of(const std::vector<std::string>& names) {
  const Skeleton skeleton = skeleton_with_names(names);
  return mirror_pairs(skeleton, mirror_map_from_names(skeleton));
}

using Pairs = std::vector<std::pair<std::string, std::string>>;

TEST(MirrorMap, PairsEveryNamingConvention) {
  EXPECT_EQ(pairs_of({"Hips", "LeftUpLeg", "RightUpLeg", "Spine"}),
            (Pairs{{"LeftUpLeg", "RightUpLeg"}}));
  EXPECT_EQ(pairs_of({"joint_Root", "Foot_R", "Foot_L", "Hand_L", "Hand_R"}),
            (Pairs{{"Foot_L", "Foot_R"}, {"Hand_L", "Hand_R"}}));
  EXPECT_EQ(pairs_of({"root", "L_thigh", "R_thigh"}), (Pairs{{"L_thigh", "R_thigh"}}));
  EXPECT_EQ(pairs_of({"hip", "lShldr", "rShldr", "lThigh", "rThigh"}),
            (Pairs{{"lShldr", "rShldr"}, {"lThigh", "rThigh"}}));
  EXPECT_EQ(pairs_of({"pelvis", "thigh.l", "thigh.r"}), (Pairs{{"thigh.l", "thigh.r"}}));
  EXPECT_EQ(pairs_of({"Bip01", "Bip01_L_Foot", "Bip01_R_Foot"}),
            (Pairs{{"Bip01_L_Foot", "Bip01_R_Foot"}}));
  EXPECT_EQ(pairs_of({"Hips", "left_arm", "right_arm"}), (Pairs{{"left_arm", "right_arm"}}));
  EXPECT_EQ(pairs_of({"Bip01", "Bip01 L Thigh", "Bip01 R Thigh"}),
            (Pairs{{"Bip01 L Thigh", "Bip01 R Thigh"}}));
}

TEST(MirrorMap, LeavesUnpairedAndLookalikeNamesAlone) {
  // "Root"/"Lower" start with R/L before a lower-case letter; no partner exists for LeftEye.
  EXPECT_TRUE(pairs_of({"Root", "Lower", "LeftEye", "Ribs"}).empty());
  const Skeleton skeleton = skeleton_with_names({"Root", "LeftEye", "Spine"});
  const MirrorMap map = mirror_map_from_names(skeleton);
  EXPECT_EQ(map, (MirrorMap{0, 1, 2}));
}

TEST(MirrorMap, ExplicitPairsAreChecked) {
  const Skeleton skeleton = skeleton_with_names({"a", "b", "c"});
  MirrorMap map;
  std::string error;
  ASSERT_TRUE(mirror_map_from_pairs(skeleton, {{"b", "c"}}, &map, &error));
  EXPECT_EQ(map, (MirrorMap{0, 2, 1}));
  EXPECT_FALSE(mirror_map_from_pairs(skeleton, {{"b", "x"}}, &map, &error));
  EXPECT_EQ(error, "mirror pair names unknown joint \"x\"");
  EXPECT_FALSE(mirror_map_from_pairs(skeleton, {{"b", "c"}, {"c", "a"}}, &map, &error));
  EXPECT_EQ(error, "joint \"c\" appears in more than one mirror pair");
  EXPECT_FALSE(mirror_map_from_pairs(skeleton, {{"a", "a"}}, &map, &error));
  EXPECT_EQ(error, "joint \"a\" is paired with itself");
}

// Global positions of the mirrored clip are the reflected positions of the partner joints.
void expect_positions_mirrored(const Clip& clip, const Clip& mirrored, const MirrorMap& map,
                               int axis) {
  Mat3 s = Mat3::Identity();
  s(axis, axis) = -1;
  for (int f = 0; f < clip.num_frames(); ++f) {
    const GlobalPose a = forward_kinematics(clip.skeleton, clip.frames[f]);
    const GlobalPose b = forward_kinematics(mirrored.skeleton, mirrored.frames[f]);
    for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
      EXPECT_LT((b.positions[j] - s * a.positions[map[j]]).norm(), 1e-9) << "joint " << j;
      EXPECT_LT((end_site_position(mirrored.skeleton, b, j) -
                 s * end_site_position(clip.skeleton, a, map[j]))
                    .norm(),
                1e-9);
    }
  }
}

TEST(Mirror, ReflectsGlobalPositionsOnEveryAxis) {
  const Clip clip = test::make_random_clip(test::make_biped(), 12);
  const MirrorMap map = mirror_map_from_names(clip.skeleton);
  for (int axis = 0; axis < 3; ++axis) {
    const Clip mirrored = mirror_clip(clip, map, axis);
    EXPECT_EQ(mirrored.validate(), "");
    expect_positions_mirrored(clip, mirrored, map, axis);
  }
}

TEST(Mirror, TwiceIsIdentity) {
  const Clip clip = test::make_random_clip(test::make_biped(), 12);
  const MirrorMap map = mirror_map_from_names(clip.skeleton);
  const Clip twice = mirror_clip(mirror_clip(clip, map, 0), map, 0);
  for (int f = 0; f < clip.num_frames(); ++f) {
    for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
      EXPECT_NEAR(std::abs(twice.frames[f].rotations[j].dot(clip.frames[f].rotations[j])), 1.0,
                  1e-12);
      EXPECT_LT((twice.frames[f].translations[j] - clip.frames[f].translations[j]).norm(), 1e-9);
    }
  }
}

TEST(Mirror, RestPoseOfSymmetricRigMirrorsToItself) {
  // The biped is symmetric about its local Z axis: its rest pose mirrored across world Z is itself,
  // so no local frame may pick up a spurious twist.
  Clip clip;
  clip.skeleton = test::make_biped();
  clip.frames.push_back(rest_pose(clip.skeleton));
  const Clip mirrored = mirror_clip(clip, mirror_map_from_names(clip.skeleton), 2);
  for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
    EXPECT_NEAR(std::abs(mirrored.frames[0].rotations[j].w()), 1.0, 1e-12) << j;
  }
}

TEST(Mirror, AsymmetricRigStillMirrorsPositions) {
  // Bone axes that do not follow the rig's symmetry (as in rigs whose bones point along X) are
  // handled by the rest correction; animated translations on every joint are mirrored too.
  std::vector<Joint> joints = test::make_biped().joints();
  joints[joints.size() - 1].offset = Vec3(3, -24, -5);  // right hand a little off
  Skeleton skeleton(joints);
  Clip clip = test::make_random_clip(skeleton, 6);
  for (Pose& pose : clip.frames) pose.translations[4] += Vec3(0.5, 0.2, -0.1);  // animate LeftLeg
  const MirrorMap map = mirror_map_from_names(skeleton);
  const Clip mirrored = mirror_clip(clip, map, 0);
  // The right leg (partner of the animated left leg) has an animated translation; positions of
  // every joint but the asymmetric hand's tips are exact.
  Mat3 s = Mat3::Identity();
  s(0, 0) = -1;
  for (int f = 0; f < clip.num_frames(); ++f) {
    const GlobalPose a = forward_kinematics(skeleton, clip.frames[f]);
    const GlobalPose b = forward_kinematics(skeleton, mirrored.frames[f]);
    for (const char* name : {"Hips", "Head", "LeftFoot", "RightFoot", "RightLeg", "LeftArm"}) {
      const int j = skeleton.find(name);
      EXPECT_LT((b.positions[j] - s * a.positions[map[j]]).norm(), 1e-9) << name;
    }
  }
}

}  // namespace
}  // namespace mib
