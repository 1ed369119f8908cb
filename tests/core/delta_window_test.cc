// The residual interpolation's window encoding (core/delta_window.h): the same numbers wherever
// the character stands, the interpolation back for a zero correction, and corrections placed at
// their times.
#include "mib/core/delta_window.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/core/pose_interpolation.h"
#include "mib/core/rotation.h"
#include "test_clips.h"

namespace mib {
namespace {

DeltaWindowShape shape_for(const Clip& clip) {
  DeltaWindowShape shape;
  shape.num_joints = clip.skeleton.num_joints();
  shape.context_frames = 4;
  shape.control_points = 5;
  shape.min_length = 2;
  shape.max_length = 20;
  shape.length_unit = 90.0;
  return shape;
}

// The clip turned by `yaw` about +Y and moved by `shift`.
Clip moved(const Clip& clip, double yaw, const Vec3& shift) {
  Clip out = clip;
  const Quat turn = quat_from_yaw(yaw);
  for (Pose& pose : out.frames) {
    pose.rotations[0] = turn * pose.rotations[0];
    pose.translations[0] = turn * pose.translations[0] + shift;
  }
  return out;
}

TEST(DeltaWindow, TheInputIsTheSameWhereverAndWhicheverWayTheCharacterStands) {
  const Clip clip = test::make_random_clip(test::make_biped(), 20);
  const DeltaWindowShape shape = shape_for(clip);
  const Clip other = moved(clip, 2.1, Vec3(300.0, 0.0, -120.0));
  std::vector<double> a(static_cast<size_t>(shape.input_size()));
  std::vector<double> b(a.size());
  encode_window(shape, {}, std::span<const Pose>(clip.frames.data(), 6), clip.frames[15], 9,
                a.data());
  encode_window(shape, {}, std::span<const Pose>(other.frames.data(), 6), other.frames[15], 9,
                b.data());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-9) << "input " << i;
  // The last context pose's root stands at the origin of its own frame; heights stay.
  const int last = (shape.context_frames - 1) * shape.pose_size();
  EXPECT_NEAR(a[static_cast<size_t>(last)], 0.0, 1e-12);
  EXPECT_NEAR(a[static_cast<size_t>(last + 2)], 0.0, 1e-12);
  EXPECT_NEAR(a[static_cast<size_t>(last + 1)], clip.frames[5].translations[0].y() / 90.0, 1e-12);
  // The length numbers.
  EXPECT_DOUBLE_EQ(a[a.size() - 2], 9.0 / 20.0);
  EXPECT_DOUBLE_EQ(a[a.size() - 1], 2.0 / 9.0);
}

std::vector<int> parents_of(const Skeleton& skeleton) {
  std::vector<int> parents;
  for (const Joint& joint : skeleton.joints()) parents.push_back(joint.parent);
  return parents;
}

// With global positions the input grows by 3 numbers per joint and pose: the forward kinematics
// of each pose in the last context pose's ground frame, as invariant as the rest.
TEST(DeltaWindow, GlobalPositionsAreTheForwardKinematicsInTheGroundFrame) {
  const Clip clip = test::make_random_clip(test::make_biped(), 20);
  DeltaWindowShape shape = shape_for(clip);
  const int plain_size = shape.input_size();
  shape.global_positions = true;
  const int j = shape.num_joints;
  EXPECT_EQ(shape.input_size(), plain_size + (shape.context_frames + 1) * 3 * j);
  const std::vector<int> parents = parents_of(clip.skeleton);
  const Clip other = moved(clip, -1.2, Vec3(-50.0, 0.0, 80.0));
  std::vector<double> a(static_cast<size_t>(shape.input_size()));
  std::vector<double> b(a.size());
  encode_window(shape, parents, std::span<const Pose>(clip.frames.data(), 6), clip.frames[15], 9,
                a.data());
  encode_window(shape, parents, std::span<const Pose>(other.frames.data(), 6), other.frames[15], 9,
                b.data());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-9) << "input " << i;
  // The poses come first, as without positions; the key's positions are the last slot's.
  const GroundFrame frame = ground_frame_of(clip.frames[5]);
  const GlobalPose global = forward_kinematics(clip.skeleton, clip.frames[15]);
  const size_t key = static_cast<size_t>((shape.context_frames + 1) * shape.pose_size() +
                                         shape.context_frames * 3 * j);
  for (int joint = 0; joint < j; ++joint) {
    const Vec3 expected = frame.yaw.conjugate() *
                          (global.positions[static_cast<size_t>(joint)] - frame.origin) / 90.0;
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(a[key + static_cast<size_t>(3 * joint + axis)], expected[axis], 1e-9)
          << "joint " << joint;
    }
  }
  EXPECT_DOUBLE_EQ(a[a.size() - 2], 9.0 / 20.0);
}

TEST(DeltaWindow, NoCorrectionGivesTheInterpolationBack) {
  const Clip clip = moved(test::make_random_clip(test::make_biped(), 20), -0.7, Vec3(5, 0, 9));
  const DeltaWindowShape shape = shape_for(clip);
  const std::vector<float> zero(static_cast<size_t>(shape.output_size()), 0.0f);
  const int length = 7;
  const std::vector<Pose> poses =
      decode_window(shape, clip.frames[5], clip.frames[13], length, zero.data());
  ASSERT_EQ(poses.size(), static_cast<size_t>(length));
  for (int k = 1; k <= length; ++k) {
    const Pose expected = interpolate_pose(clip.frames[5], clip.frames[13], k / 8.0);
    const Pose& got = poses[static_cast<size_t>(k - 1)];
    for (int j = 0; j < got.num_joints(); ++j) {
      // Same hemisphere as the interpolation, so L2Q (no sign alignment) sees no difference.
      EXPECT_TRUE(got.rotations[j].coeffs().isApprox(expected.rotations[j].coeffs(), 1e-9))
          << "frame " << k << " joint " << j;
      EXPECT_TRUE(got.translations[j].isApprox(expected.translations[j], 1e-9));
    }
  }
}

TEST(DeltaWindow, ControlPointsAreBlendedLinearlyAndVanishAtTheEnds) {
  std::vector<double> w(4);
  // Gap of 9 frames, 4 control points at 0.2, 0.4, 0.6, 0.8: frame 2 (t = 0.2) is point 0 alone.
  control_point_weights(4, 9, 2, w.data());
  EXPECT_NEAR(w[0], 1.0, 1e-12);
  EXPECT_NEAR(w[1] + w[2] + w[3], 0.0, 1e-12);
  // Frame 1 (t = 0.1): halfway from the start (no correction) to point 0.
  control_point_weights(4, 9, 1, w.data());
  EXPECT_NEAR(w[0], 0.5, 1e-12);
  // Frame 3 (t = 0.3): halfway between points 0 and 1.
  control_point_weights(4, 9, 3, w.data());
  EXPECT_NEAR(w[0], 0.5, 1e-12);
  EXPECT_NEAR(w[1], 0.5, 1e-12);
  // Frame 9 (t = 0.9): halfway from point 3 to the key (no correction).
  control_point_weights(4, 9, 9, w.data());
  EXPECT_NEAR(w[3], 0.5, 1e-12);
  EXPECT_NEAR(w[0] + w[1] + w[2], 0.0, 1e-12);
}

TEST(DeltaWindow, ARootCorrectionMovesTheRootInTheGroundFrame) {
  const Clip clip = moved(test::make_random_clip(test::make_biped(), 20), 1.3, Vec3(-40, 0, 7));
  DeltaWindowShape shape = shape_for(clip);
  shape.control_points = 1;  // at the gap's middle
  std::vector<float> correction(static_cast<size_t>(shape.output_size()), 0.0f);
  correction[0] = 0.5f;  // half a length unit forward along the ground frame's x
  const std::vector<Pose> poses =
      decode_window(shape, clip.frames[5], clip.frames[11], 5, correction.data());
  const Pose middle = interpolate_pose(clip.frames[5], clip.frames[11], 0.5);
  const Vec3 along = ground_frame_of(clip.frames[5]).yaw * Vec3::UnitX();
  EXPECT_TRUE((poses[2].translations[0] - middle.translations[0]).isApprox(45.0 * along, 1e-6));
  for (int j = 0; j < middle.num_joints(); ++j) {
    EXPECT_LT(quat_angle_between(poses[2].rotations[j], middle.rotations[j]), 1e-9);
  }
}

TEST(DeltaWindow, ShapesOutOfRangeAreNamed) {
  DeltaWindowShape shape;
  EXPECT_NE(shape.validate().find("joint"), std::string::npos);
  shape.num_joints = 22;
  EXPECT_EQ(shape.validate(), "");
  shape.max_length = 2;
  EXPECT_NE(shape.validate().find("gap lengths"), std::string::npos);
  shape.max_length = 45;
  shape.length_unit = 0.0;
  EXPECT_NE(shape.validate().find("unit"), std::string::npos);
}

}  // namespace
}  // namespace mib
