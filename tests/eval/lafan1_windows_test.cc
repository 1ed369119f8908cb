// Window cutting and canonicalisation: the reference's loop bound, centring on the window's mean
// root position, and facing +X at the key frame.
#include "mib/eval/lafan1_windows.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/profile_io.h"
#include "test_support.h"

namespace mib::eval {
namespace {

TEST(WindowStarts, StrictLoopBoundAsTheReference) {
  EXPECT_EQ(window_starts(100, {50, 20}), (std::vector<int>{0, 20, 40}));
  EXPECT_EQ(window_starts(90, {50, 20}), (std::vector<int>{0, 20}));  // [40, 90) ends on T
  EXPECT_EQ(window_starts(51, {50, 20}), (std::vector<int>{0}));
  EXPECT_TRUE(window_starts(50, {50, 20}).empty());
}

TEST(HorizontalFacing, LocalYAxisProjected) {
  // Rotating -90 degrees about X takes (0, 1, 0) to (0, 0, -1)... and +90 to (0, 0, 1).
  const Quat q = quat_from_axis_angle(0, degrees_to_radians(90.0));
  EXPECT_TRUE(horizontal_facing(q, Vec3::UnitY()).isApprox(Vec3::UnitZ(), 1e-12));
  // Pointing straight up has no horizontal facing: +X by convention.
  EXPECT_TRUE(horizontal_facing(Quat::Identity(), Vec3::UnitY()).isApprox(Vec3::UnitX()));
}

// The walker faces +Z and glides along it; turned by 60 degrees about Y and moved away, its
// canonical windows must glide along +X around the origin.
TEST(Canonicalise, CentresAndFacesPlusX) {
  Clip clip = read_bvh(mib::test::fixture_path("eval/walker.bvh"));
  const Quat turn = quat_from_yaw(degrees_to_radians(60.0));
  for (Pose& pose : clip.frames) {
    pose.translations[0] = turn * pose.translations[0] + Vec3(300.0, 0.0, -120.0);
    pose.rotations[0] = turn * pose.rotations[0];
  }
  Canonicalisation canon;
  canon.facing_axis = Vec3::UnitZ();  // the walker's forward in its hips' frame
  const std::vector<MotionWindow> windows = cut_windows(clip, 3, {50, 40}, canon, 30);
  ASSERT_EQ(windows.size(), 3u);
  EXPECT_EQ(windows[1].clip_index, 3);
  EXPECT_EQ(windows[1].start, 40);
  ASSERT_EQ(windows[1].frames.size(), 30u);  // kept prefix
  const std::vector<Pose>& frames = windows[1].frames;
  // Centred on the mean of all 50 frames (24.5 cm along the path from frame 0), facing +X.
  EXPECT_NEAR(frames[0].translations[0].x(), -24.5, 1e-9);
  EXPECT_NEAR(frames[0].translations[0].z(), 0.0, 1e-9);
  EXPECT_NEAR(frames[0].translations[0].y(), 95.0, 1e-9);
  const Vec3 step = frames[10].translations[0] - frames[9].translations[0];
  EXPECT_TRUE(step.isApprox(Vec3(1.0, 0.0, 0.0), 1e-9));
  EXPECT_TRUE(
      horizontal_facing(frames[9].rotations[0], canon.facing_axis).isApprox(Vec3::UnitX(), 1e-12));
  // Other joints keep their local transforms.
  EXPECT_TRUE(frames[0].rotations[1].isApprox(clip.frames[40].rotations[1]));
}

TEST(Canonicalise, RootBoneBelowJointZero) {
  // A static joint 0 (as Bandai Namco's joint_Root) above the moving hips: centring and facing
  // follow the hips and move joint 0.
  std::vector<Joint> joints(2);
  joints[0].name = "joint_Root";
  joints[1] = {"Hips", 0, Vec3::Zero(), std::nullopt, {}};
  const Skeleton skeleton(joints);
  MotionWindow window;
  for (int f = 0; f < 12; ++f) {
    Pose pose = rest_pose(skeleton);
    pose.translations[1] = Vec3(100.0 + f, 90.0, 50.0);
    pose.rotations[1] = quat_from_yaw(degrees_to_radians(-90.0));  // facing (local +Z) is -X
    window.frames.push_back(pose);
  }
  Canonicalisation canon;
  canon.root_joint = 1;
  canon.facing_axis = Vec3::UnitZ();
  canonicalise_window(skeleton, canon, &window);
  const Quat hips = window.frames[9].rotations[0] * window.frames[9].rotations[1];
  EXPECT_TRUE(horizontal_facing(hips, canon.facing_axis).isApprox(Vec3::UnitX(), 1e-12));
  const Vec3 hips0 = window.frames[0].rotations[0] * window.frames[0].translations[1] +
                     window.frames[0].translations[0];
  // Mean hips x was 105.5; the first frame sat 5.5 behind it along the old -X facing... now +X.
  EXPECT_TRUE(hips0.isApprox(Vec3(5.5, 90.0, 0.0), 1e-9)) << hips0.transpose();
}

TEST(DeriveFacingAxis, SnapsToTheHipsForwardAxis) {
  const Clip clip = read_bvh(mib::test::fixture_path("eval/walker.bvh"));
  const SkeletonProfile profile = read_profile(mib::test::fixture_path("eval/walker_profile.json"));
  std::vector<const Pose*> frames;
  for (const Pose& pose : clip.frames) frames.push_back(&pose);
  EXPECT_TRUE(derive_facing_axis(clip.skeleton, profile, frames).isApprox(Vec3::UnitZ()));
  SkeletonProfile broken = profile;
  broken.left_shoulder = "Nope";
  EXPECT_THROW(derive_facing_axis(clip.skeleton, broken, frames), Error);
}

}  // namespace
}  // namespace mib::eval
