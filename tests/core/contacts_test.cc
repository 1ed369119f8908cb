#include "mib/core/contacts.h"

#include <gtest/gtest.h>

#include "core/test_clips.h"
#include "mib/core/clip_ops.h"
#include "mib/core/mirror.h"

namespace mib {
namespace {

SkeletonProfile feet_profile() {
  SkeletonProfile profile;
  profile.contacts = {{"LeftFoot", true, 0.05, 1.0}, {"RightFoot", true, 0.05, 1.0}};
  return profile;
}

// A biped in metres standing with its right toe tip on the ground; the left foot is lifted on
// frames 10-19 and the whole body slides fast on frames 30-39.
Clip stepping_clip() {
  Clip clip;
  clip.skeleton = test::make_biped();
  for (int f = 0; f < 40; ++f) {
    Pose pose = rest_pose(clip.skeleton);
    pose.translations[0] = Vec3(f >= 30 ? 5.0 * (f - 30) : 0.0, 89.0, 0.0);
    if (f >= 10 && f < 20) {
      pose.rotations[clip.skeleton.find("LeftUpLeg")] = quat_from_axis_angle(2, 0.6);
    }
    clip.frames.push_back(pose);
  }
  scale_clip(&clip, 0.01);
  return clip;
}

std::vector<GlobalPose> global_poses(const Clip& clip) {
  std::vector<GlobalPose> poses;
  for (const Pose& pose : clip.frames) poses.push_back(forward_kinematics(clip.skeleton, pose));
  return poses;
}

TEST(Contacts, HeightAndSpeedThresholds) {
  const Clip clip = stepping_clip();
  std::vector<ContactSensor> sensors;
  std::string error;
  ASSERT_TRUE(resolve_contact_sensors(feet_profile(), clip.skeleton, &sensors, &error)) << error;
  const auto contacts = detect_contacts(clip.skeleton, global_poses(clip), sensors, 30.0);
  ASSERT_EQ(contacts.size(), 40u);
  for (int f = 0; f < 40; ++f) {
    // Frame 20 is back on the ground but arrives fast (the backward difference sees the drop).
    const bool lifted = f >= 10 && f <= 20;
    // Sliding at 5 cm per frame = 1.5 m/s exceeds 1 m/s (frame 30 is still slow: it is the start).
    const bool sliding = f >= 31;
    EXPECT_EQ(contacts[f][0], (!lifted && !sliding) ? 1.0f : 0.0f) << f;
    EXPECT_EQ(contacts[f][1], sliding ? 0.0f : 1.0f) << f;
  }
}

TEST(Contacts, MirroringSwapsContacts) {
  const Clip clip = stepping_clip();
  const Clip mirrored = mirror_clip(clip, mirror_map_from_names(clip.skeleton), 0);
  std::vector<ContactSensor> sensors;
  std::string error;
  ASSERT_TRUE(resolve_contact_sensors(feet_profile(), clip.skeleton, &sensors, &error));
  const auto original = detect_contacts(clip.skeleton, global_poses(clip), sensors, 30.0);
  const auto swapped = detect_contacts(clip.skeleton, global_poses(mirrored), sensors, 30.0);
  for (int f = 0; f < 40; ++f) {
    EXPECT_EQ(swapped[f][0], original[f][1]) << f;
    EXPECT_EQ(swapped[f][1], original[f][0]) << f;
  }
}

TEST(Contacts, ResolveNamesMissingBonesAndEndSites) {
  const Skeleton skeleton = test::make_biped();
  std::vector<ContactSensor> sensors;
  std::string error;
  SkeletonProfile profile;
  profile.contacts = {{"LeftToe", false, 0.1, 1.0}};
  EXPECT_FALSE(resolve_contact_sensors(profile, skeleton, &sensors, &error));
  EXPECT_EQ(error,
            "profile field \"contacts[0].bone\" names bone \"LeftToe\", which the skeleton does "
            "not have");
  profile.contacts = {{"LeftLeg", true, 0.1, 1.0}};
  EXPECT_FALSE(resolve_contact_sensors(profile, skeleton, &sensors, &error));
  EXPECT_EQ(error,
            "profile field \"contacts[0].end_site\" asks for the end site of \"LeftLeg\", which "
            "has none");
}

}  // namespace
}  // namespace mib
