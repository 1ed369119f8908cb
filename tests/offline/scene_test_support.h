// Helpers for the GLB and scene-import tests: a small synthetic clip and comparisons of clips by
// world joint positions (joint order may differ between formats, so joints are matched by name).
#ifndef MIB_TESTS_OFFLINE_SCENE_TEST_SUPPORT_H_
#define MIB_TESTS_OFFLINE_SCENE_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "mib/core/clip.h"
#include "mib/core/kinematics.h"
#include "mib/core/rotation.h"

namespace mib::test {

// A temporary file path unique to the running test.
inline std::string temp_path(const std::string& file_name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      (std::string("mib_") + info->test_suite_name() + "_" + info->name());
  std::filesystem::create_directories(dir);
  return (dir / file_name).string();
}

// Five joints in centimetres: a root with position channels, a spine and head (end site), and an
// arm whose translation is animated (position channels on a non-root joint, as in the Bandai Namco
// data), with large rotations, including one past 180 degrees over the clip.
inline Clip make_small_clip(int num_frames = 7, double fps = 30.0) {
  std::vector<Joint> joints(5);
  const std::vector<Channel> six = {Channel::kXposition, Channel::kYposition, Channel::kZposition,
                                    Channel::kZrotation, Channel::kXrotation, Channel::kYrotation};
  const std::vector<Channel> three = {Channel::kZrotation, Channel::kXrotation,
                                      Channel::kYrotation};
  joints[0] = {"Hips", -1, Vec3(0, 0, 0), std::nullopt, six};
  joints[1] = {"Spine", 0, Vec3(0, 12, 1), std::nullopt, three};
  joints[2] = {"Head", 1, Vec3(0, 45, 0), Vec3(0, 18, 2), three};
  joints[3] = {"LeftArm", 1, Vec3(15, 40, 0), std::nullopt, six};
  joints[4] = {"LeftHand", 3, Vec3(30, 0, 0), Vec3(8, 0, 0), three};
  Clip clip;
  clip.skeleton = Skeleton(joints);
  clip.frame_time = 1.0 / fps;
  const EulerOrder order{{2, 0, 1}};
  for (int f = 0; f < num_frames; ++f) {
    const double t = num_frames > 1 ? static_cast<double>(f) / (num_frames - 1) : 0.0;
    Pose pose;
    pose.translations = {Vec3(5 + 40 * t, 95 + 3 * std::sin(6 * t), -10 + 60 * t), joints[1].offset,
                         joints[2].offset, joints[3].offset + Vec3(0, 2 * t, -3 * t),
                         joints[4].offset};
    pose.rotations = {
        quat_from_euler(Vec3(0.1 * t, -0.2 + 0.3 * t, 4.0 * t), order),  // yaw sweeps ~230 deg
        quat_from_euler(Vec3(0.2 * t, 0.3 * t, -0.1), order),
        quat_from_euler(Vec3(-0.3, 0.5 * t, 0.2 * t), order),
        quat_from_euler(Vec3(1.2 * t, 0.1, -0.8 * t), order),
        quat_from_euler(Vec3(0.0, 1.5 * t, 0.0), order)};
    clip.frames.push_back(pose);
  }
  return clip;
}

// Expects that joints of the same name, and their end sites, have the same world positions in
// `expected` and `actual` (multiplied by `actual_to_expected` to compare in `expected`'s units),
// at every `step`-th frame and the last.
inline void expect_same_world_positions(const Clip& expected, const Clip& actual,
                                        double actual_to_expected, double tolerance, int step = 1) {
  ASSERT_EQ(expected.num_frames(), actual.num_frames());
  ASSERT_EQ(expected.skeleton.num_joints(), actual.skeleton.num_joints());
  std::vector<int> frames;
  for (int f = 0; f < expected.num_frames(); f += std::max(step, 1)) frames.push_back(f);
  if (expected.num_frames() > 0) frames.push_back(expected.num_frames() - 1);
  for (const int f : frames) {
    const GlobalPose a = forward_kinematics(expected.skeleton, expected.frames[f]);
    const GlobalPose b = forward_kinematics(actual.skeleton, actual.frames[f]);
    for (int j = 0; j < expected.skeleton.num_joints(); ++j) {
      const std::string& name = expected.skeleton.joint(j).name;
      const int k = actual.skeleton.find(name);
      ASSERT_GE(k, 0) << "joint " << name << " missing";
      const double error = (a.positions[j] - b.positions[k] * actual_to_expected).norm();
      ASSERT_LT(error, tolerance) << "joint " << name << " frame " << f;
      ASSERT_EQ(expected.skeleton.joint(j).end_site.has_value(),
                actual.skeleton.joint(k).end_site.has_value())
          << "end site of " << name;
      if (expected.skeleton.joint(j).end_site) {
        const double end_error = (end_site_position(expected.skeleton, a, j) -
                                  end_site_position(actual.skeleton, b, k) * actual_to_expected)
                                     .norm();
        ASSERT_LT(end_error, tolerance) << "end site of " << name << " frame " << f;
      }
    }
  }
}

}  // namespace mib::test

#endif  // MIB_TESTS_OFFLINE_SCENE_TEST_SUPPORT_H_
