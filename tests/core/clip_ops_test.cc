#include "mib/core/clip_ops.h"

#include <gtest/gtest.h>

#include "core/test_clips.h"
#include "mib/core/kinematics.h"

namespace mib {
namespace {

TEST(Continuity, RemovesSignFlips) {
  Clip clip = test::make_random_clip(test::make_biped(), 10);
  for (int f = 1; f < clip.num_frames(); f += 2) {
    for (Quat& q : clip.frames[f].rotations) q.coeffs() = -q.coeffs();
  }
  make_quaternions_continuous(&clip);
  for (int f = 1; f < clip.num_frames(); ++f) {
    for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
      EXPECT_GE(clip.frames[f].rotations[j].dot(clip.frames[f - 1].rotations[j]), 0.0);
    }
  }
}

TEST(Resample, FrameCountsAndEndpoints) {
  const Clip clip = test::make_random_clip(test::make_biped(), 31);  // 1 s at 30 fps
  const Clip up = resample(clip, 60.0);
  EXPECT_EQ(up.num_frames(), 61);
  EXPECT_DOUBLE_EQ(up.frame_time, 1.0 / 60.0);
  const Clip down = resample(clip, 10.0);
  EXPECT_EQ(down.num_frames(), 11);
  EXPECT_TRUE(down.frames.back().translations[0].isApprox(clip.frames.back().translations[0]));
  EXPECT_NEAR(std::abs(down.frames.back().rotations[3].dot(clip.frames.back().rotations[3])), 1.0,
              1e-12);
  EXPECT_EQ(resample(Clip{clip.skeleton, {}, clip.frame_time}, 60.0).num_frames(), 0);
}

TEST(Resample, MidpointIsSlerpAndLerp) {
  const Clip clip = test::make_random_clip(test::make_biped(), 2);
  const Clip up = resample(clip, 2.0 / clip.frame_time);  // one frame between each pair
  ASSERT_EQ(up.num_frames(), 3);
  const Quat expected = clip.frames[0].rotations[4].slerp(0.5, clip.frames[1].rotations[4]);
  EXPECT_NEAR(std::abs(up.frames[1].rotations[4].dot(expected)), 1.0, 1e-12);
  EXPECT_TRUE(up.frames[1].translations[0].isApprox(
      0.5 * (clip.frames[0].translations[0] + clip.frames[1].translations[0]), 1e-12));
}

TEST(Resample, UpThenDownRoundTrips) {
  const Clip clip = test::make_random_clip(test::make_biped(), 40);
  const Clip back = resample(resample(clip, 120.0), 30.0);
  ASSERT_EQ(back.num_frames(), clip.num_frames());
  for (int f = 0; f < clip.num_frames(); ++f) {
    const GlobalPose a = forward_kinematics(clip.skeleton, clip.frames[f]);
    const GlobalPose b = forward_kinematics(back.skeleton, back.frames[f]);
    for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
      EXPECT_LT((a.positions[j] - b.positions[j]).norm(), 1e-9);
    }
  }
}

TEST(Scale, ScalesEveryLength) {
  Clip clip = test::make_random_clip(test::make_biped(), 3);
  const GlobalPose before = forward_kinematics(clip.skeleton, clip.frames[2]);
  scale_clip(&clip, 0.01);
  const GlobalPose after = forward_kinematics(clip.skeleton, clip.frames[2]);
  for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
    EXPECT_TRUE(after.positions[j].isApprox(0.01 * before.positions[j], 1e-12));
  }
  EXPECT_TRUE(clip.skeleton.joint(clip.skeleton.find("Head")).end_site->isApprox(Vec3(0, .15, 0)));
}

TEST(Reverse, PlaysTheFramesBackwards) {
  const Clip clip = test::make_random_clip(test::make_biped(), 4);
  const Clip reversed = reverse_clip(clip);
  ASSERT_EQ(reversed.num_frames(), 4);
  EXPECT_EQ(reversed.frame_time, clip.frame_time);
  for (int f = 0; f < 4; ++f) {
    const Pose& a = reversed.frames[static_cast<size_t>(f)];
    const Pose& b = clip.frames[static_cast<size_t>(3 - f)];
    for (size_t j = 0; j < a.rotations.size(); ++j) {
      EXPECT_TRUE(a.rotations[j].coeffs() == b.rotations[j].coeffs());
      EXPECT_TRUE(a.translations[j] == b.translations[j]);
    }
  }
  EXPECT_EQ(reverse_clip(Clip{}).num_frames(), 0);
}

TEST(Units, GuessesFromBodySize) {
  Clip clip = test::make_random_clip(test::make_biped(), 1);
  EXPECT_STREQ(guess_length_unit(clip), "cm");
  scale_clip(&clip, 0.01);
  EXPECT_STREQ(guess_length_unit(clip), "m");
  scale_clip(&clip, 1000.0);
  EXPECT_STREQ(guess_length_unit(clip), "mm");
  EXPECT_STREQ(guess_length_unit(Clip{}), "unknown");
}

TEST(Units, IgnoresDistanceFromTheOrigin) {
  // A character in centimetres standing 5 m from the origin is still in centimetres.
  Clip clip = test::make_random_clip(test::make_biped(), 1);
  clip.frames[0].translations[0] += Vec3(0, 0, -500);
  EXPECT_STREQ(guess_length_unit(clip), "cm");
}

TEST(Validate, RejectsBrokenClips) {
  Clip clip = test::make_random_clip(test::make_biped(), 3);
  EXPECT_EQ(clip.validate(), "");
  Clip bad = clip;
  bad.frame_time = 0.0;
  EXPECT_NE(bad.validate().find("frame time"), std::string::npos);
  bad = clip;
  bad.frames[1].rotations[2].coeffs() *= 2.0;
  EXPECT_EQ(bad.validate(), "frame 1: rotation of joint 2 is not a unit quaternion");
  bad = clip;
  bad.frames[2].translations.pop_back();
  EXPECT_NE(bad.validate().find("frame 2"), std::string::npos);
  std::vector<Joint> joints = clip.skeleton.joints();
  joints[3].parent = 5;
  EXPECT_EQ(Skeleton(joints).validate(),
            "joint 3 (\"LeftUpLeg\"): parent index 5 must refer to an earlier joint");
  joints = clip.skeleton.joints();
  joints[4].name = "Hips";
  EXPECT_EQ(Skeleton(joints).validate(), "joint 4 (\"Hips\"): duplicate name");
}

}  // namespace
}  // namespace mib
