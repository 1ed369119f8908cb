// The C API on a random model of the test biped: the whole cycle, partial targets and end
// effectors, and every error path.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "mib/mib.h"
#include "runtime/controller_test_support.h"

namespace mib {
namespace {

struct ModelFile {
  ModelFile() {
    path = (std::filesystem::temp_directory_path() /
            ("mib_c_api_test_" + std::to_string(::getpid()) + ".mib"))
               .string();
    std::string error;
    EXPECT_TRUE(write_model(path, test::make_biped_model(), WeightPrecision::kFloat32, &error))
        << error;
  }
  ~ModelFile() { std::filesystem::remove(path); }
  std::string path;
};

TEST(CApi, StartsStepsToTheKeyAndReturnsPoses) {
  const ModelFile file;
  mib_character* c = nullptr;
  ASSERT_EQ(mib_create(file.path.c_str(), &c), MIB_OK) << mib_last_error();
  const int joints = mib_joint_count(c);
  EXPECT_EQ(joints, 13);
  EXPECT_STREQ(mib_joint_name(c, 0), "Hips");
  EXPECT_EQ(mib_joint_parent(c, 0), -1);
  EXPECT_EQ(mib_joint_name(c, joints), nullptr);
  EXPECT_EQ(mib_frame_rate(c), 30.0);
  EXPECT_EQ(mib_unit_scale(c), 0.01);
  EXPECT_EQ(mib_style_count(c), 2);
  EXPECT_STREQ(mib_style_name(c, 1), "Style1");

  std::vector<float> rotations(static_cast<size_t>(4 * joints * 5));
  std::vector<float> translations(static_cast<size_t>(3 * joints * 5));
  for (int f = 0; f < 5; ++f) {
    ASSERT_EQ(
        mib_rest_pose(c, rotations.data() + 4 * joints * f, translations.data() + 3 * joints * f),
        MIB_OK);
    translations[static_cast<size_t>(3 * joints * f + 2)] += 3.0f * static_cast<float>(f);
  }
  EXPECT_EQ(mib_step(c), MIB_ERROR_STATE);  // not started
  ASSERT_EQ(mib_start(c, rotations.data(), translations.data(), 5), MIB_OK) << mib_last_error();
  EXPECT_EQ(mib_step(c), MIB_ERROR_STATE);  // no target
  EXPECT_NE(std::string(mib_last_error()).find("mib_set_target"), std::string::npos);

  std::vector<float> target_rotations(rotations.begin(), rotations.begin() + 4 * joints);
  std::vector<float> target_translations(translations.begin(), translations.begin() + 3 * joints);
  target_translations[2] = 150.0f;
  target_rotations[0] = std::cos(0.4f);
  target_rotations[2] = std::sin(0.4f);  // the hips turned about +Y
  const float style[2] = {0.0f, 1.0f};
  ASSERT_EQ(mib_set_target(c, target_rotations.data(), target_translations.data(), 20, style),
            MIB_OK)
      << mib_last_error();
  EXPECT_EQ(mib_frames_to_target(c), 20);
  std::vector<float> positions(static_cast<size_t>(3 * joints));
  while (mib_frames_to_target(c) > 0) {
    ASSERT_EQ(mib_step(c), MIB_OK) << mib_last_error();
    ASSERT_EQ(mib_get_positions(c, positions.data()), MIB_OK);
    for (float p : positions) ASSERT_TRUE(std::isfinite(p));
  }
  EXPECT_EQ(mib_diverged_frames(c), 0);
  EXPECT_EQ(mib_diverged_frames(nullptr), 0);
  std::vector<float> out_rotations(static_cast<size_t>(4 * joints));
  std::vector<float> out_translations(static_cast<size_t>(3 * joints));
  ASSERT_EQ(mib_get_pose(c, out_rotations.data(), out_translations.data()), MIB_OK);
  // At the key the pose is the target (up to float rounding and quaternion sign).
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(out_translations[static_cast<size_t>(i)],
                target_translations[static_cast<size_t>(i)], 1e-3);
  const float dot = out_rotations[0] * target_rotations[0] + out_rotations[2] * target_rotations[2];
  EXPECT_NEAR(std::abs(dot), 1.0f, 1e-5f);
  mib_destroy(c);
}

// The test biped in a walking pose with bent knees (clip units: centimetres), `forward` cm along
// +Z: joints x 4 rotation floats and joints x 3 translations.
void bent_pose(mib_character* c, float forward, std::vector<float>* rotations,
               std::vector<float>* translations) {
  const int joints = mib_joint_count(c);
  rotations->assign(static_cast<size_t>(4 * joints), 0.0f);
  translations->assign(static_cast<size_t>(3 * joints), 0.0f);
  ASSERT_EQ(mib_rest_pose(c, rotations->data(), translations->data()), MIB_OK);
  auto set = [&](const char* name, const Quat& q) {
    for (int j = 0; j < joints; ++j) {
      if (std::string(mib_joint_name(c, j)) != name) continue;
      (*rotations)[static_cast<size_t>(4 * j)] = static_cast<float>(q.w());
      (*rotations)[static_cast<size_t>(4 * j + 1)] = static_cast<float>(q.x());
      (*rotations)[static_cast<size_t>(4 * j + 2)] = static_cast<float>(q.y());
      (*rotations)[static_cast<size_t>(4 * j + 3)] = static_cast<float>(q.z());
    }
  };
  set("Hips", quat_from_yaw(kPi / 2));
  for (const char* up : {"LeftUpLeg", "RightUpLeg"}) set(up, quat_from_axis_angle(2, -0.25));
  for (const char* knee : {"LeftLeg", "RightLeg"}) set(knee, quat_from_axis_angle(2, 0.5));
  (*translations)[1] = 85.0f;
  (*translations)[2] = forward;
}

int joint_named(mib_character* c, const char* name) {
  for (int j = 0; j < mib_joint_count(c); ++j) {
    if (std::string(mib_joint_name(c, j)) == name) return j;
  }
  return -1;
}

TEST(CApi, PartialTargetsAndEffectorsAreReachedWithinAMillimetre) {
  const ModelFile file;
  mib_character* c = nullptr;
  ASSERT_EQ(mib_create(file.path.c_str(), &c), MIB_OK) << mib_last_error();
  const int joints = mib_joint_count(c);
  ASSERT_EQ(mib_effector_count(c), 4);
  EXPECT_STREQ(mib_joint_name(c, mib_effector_joint(c, 0)), "LeftHand");
  EXPECT_EQ(mib_effector_joint(c, 4), -1);
  std::vector<float> context_rotations, context_translations;
  for (int f = 0; f < 5; ++f) {
    std::vector<float> r, t;
    bent_pose(c, 3.0f * static_cast<float>(f), &r, &t);
    context_rotations.insert(context_rotations.end(), r.begin(), r.end());
    context_translations.insert(context_translations.end(), t.begin(), t.end());
  }
  ASSERT_EQ(mib_start(c, context_rotations.data(), context_translations.data(), 5), MIB_OK)
      << mib_last_error();

  // The pose 1.2 m ahead; only the hips and the left foot pinned; the right hand at a point.
  std::vector<float> rotations, translations;
  bent_pose(c, 132.0f, &rotations, &translations);
  const int pinned[2] = {joint_named(c, "Hips"), joint_named(c, "LeftFoot")};
  ASSERT_EQ(
      mib_set_partial_target(c, rotations.data(), translations.data(), pinned, 2, 30, nullptr),
      MIB_OK)
      << mib_last_error();
  std::vector<float> target_positions(static_cast<size_t>(3 * joints));
  {
    // Where the key's joints are: a start from the key pose alone.
    mib_character* probe = nullptr;
    ASSERT_EQ(mib_create(file.path.c_str(), &probe), MIB_OK);
    ASSERT_EQ(mib_start(probe, rotations.data(), translations.data(), 1), MIB_OK);
    ASSERT_EQ(mib_get_positions(probe, target_positions.data()), MIB_OK);
    mib_destroy(probe);
  }
  const int hand = joint_named(c, "RightHand");
  const float point[3] = {target_positions[static_cast<size_t>(3 * hand)] + 5.0f,
                          target_positions[static_cast<size_t>(3 * hand + 1)] + 15.0f,
                          target_positions[static_cast<size_t>(3 * hand + 2)] + 10.0f};
  ASSERT_EQ(mib_set_effector_target(c, hand, point), MIB_OK) << mib_last_error();
  std::vector<float> positions(static_cast<size_t>(3 * joints));
  while (mib_frames_to_target(c) > 0) {
    ASSERT_EQ(mib_step(c), MIB_OK) << mib_last_error();
    ASSERT_EQ(mib_get_positions(c, positions.data()), MIB_OK);
    for (float p : positions) ASSERT_TRUE(std::isfinite(p));
  }
  auto distance_cm = [&](int joint, const float* target) {
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double d = positions[static_cast<size_t>(3 * joint + i)] - target[i];
      sum += d * d;
    }
    return std::sqrt(sum);
  };
  EXPECT_LT(distance_cm(hand, point), 0.1);  // 1 mm
  for (int j : pinned) {
    EXPECT_LT(distance_cm(j, target_positions.data() + 3 * j), 0.1) << mib_joint_name(c, j);
  }
  double position = -1.0, rotation = -1.0, effector = -1.0;
  ASSERT_EQ(mib_last_reach_error(c, &position, &rotation, &effector), MIB_OK);
  EXPECT_GT(effector, 0.0);  // centimetres, before the correction
  EXPECT_GE(position, 0.0);
  EXPECT_GE(rotation, 0.0);
  EXPECT_EQ(mib_last_reach_error(c, nullptr, nullptr, nullptr), MIB_OK);

  // Errors: not an effector, not finite, no target ahead, a joint that cannot be pinned.
  bent_pose(c, 200.0f, &rotations, &translations);
  ASSERT_EQ(
      mib_set_partial_target(c, rotations.data(), translations.data(), nullptr, 0, 20, nullptr),
      MIB_OK)
      << mib_last_error();
  EXPECT_EQ(mib_set_effector_target(c, joint_named(c, "Head"), point), MIB_ERROR_ARGUMENT);
  EXPECT_NE(std::string(mib_last_error()).find("not an end effector"), std::string::npos)
      << mib_last_error();
  const float bad[3] = {0.0f, std::nanf(""), 0.0f};
  EXPECT_EQ(mib_set_effector_target(c, hand, bad), MIB_ERROR_ARGUMENT);
  EXPECT_NE(std::string(mib_last_error()).find("not finite"), std::string::npos);
  const float far[3] = {0.0f, 5000.0f, 0.0f};
  EXPECT_EQ(mib_set_effector_target(c, hand, far), MIB_ERROR_ARGUMENT);
  EXPECT_NE(std::string(mib_last_error()).find("cannot reach"), std::string::npos);
  EXPECT_EQ(mib_set_effector_target(c, hand, nullptr), MIB_ERROR_ARGUMENT);
  const int head = joint_named(c, "Head");
  EXPECT_EQ(mib_set_partial_target(c, rotations.data(), translations.data(), &head, 1, 20, nullptr),
            MIB_ERROR_ARGUMENT);
  EXPECT_NE(std::string(mib_last_error())
                .find("cannot be pinned (the root bone and the end "
                      "effectors can: Hips, LeftHand"),
            std::string::npos)
      << mib_last_error();
  EXPECT_EQ(
      mib_set_partial_target(c, rotations.data(), translations.data(), nullptr, 1, 20, nullptr),
      MIB_ERROR_ARGUMENT);
  while (mib_frames_to_target(c) > 0) ASSERT_EQ(mib_step(c), MIB_OK);
  EXPECT_EQ(mib_set_effector_target(c, hand, point), MIB_ERROR_STATE);
  EXPECT_EQ(mib_effector_count(nullptr), 0);
  EXPECT_EQ(mib_last_reach_error(nullptr, &position, nullptr, nullptr), MIB_ERROR_ARGUMENT);
  mib_destroy(c);
}

TEST(CApi, ReportsErrorsWithoutCrashing) {
  mib_character* c = nullptr;
  EXPECT_EQ(mib_create("/nonexistent/model.mib", &c), MIB_ERROR_FILE);
  EXPECT_EQ(c, nullptr);
  EXPECT_NE(std::string(mib_last_error()).find("/nonexistent/model.mib"), std::string::npos);
  EXPECT_EQ(mib_create(nullptr, &c), MIB_ERROR_ARGUMENT);
  mib_destroy(nullptr);  // allowed
  EXPECT_EQ(mib_joint_count(nullptr), 0);

  const ModelFile file;
  ASSERT_EQ(mib_create(file.path.c_str(), &c), MIB_OK);
  const int joints = mib_joint_count(c);
  std::vector<float> rotations(static_cast<size_t>(4 * joints)),
      translations(static_cast<size_t>(3 * joints));
  ASSERT_EQ(mib_rest_pose(c, rotations.data(), translations.data()), MIB_OK);
  EXPECT_EQ(mib_set_target(c, rotations.data(), translations.data(), 10, nullptr), MIB_ERROR_STATE);
  EXPECT_EQ(mib_start(c, rotations.data(), translations.data(), 0), MIB_ERROR_ARGUMENT);
  translations[1] = std::nanf("");
  EXPECT_EQ(mib_start(c, rotations.data(), translations.data(), 1), MIB_ERROR_ARGUMENT);
  EXPECT_NE(std::string(mib_last_error()).find("not finite"), std::string::npos);
  translations[1] = 0.0f;
  ASSERT_EQ(mib_start(c, rotations.data(), translations.data(), 1), MIB_OK) << mib_last_error();
  EXPECT_EQ(mib_set_target(c, rotations.data(), translations.data(), 0, nullptr),
            MIB_ERROR_ARGUMENT);
  EXPECT_NE(std::string(mib_last_error()).find("at least one frame"), std::string::npos);
  EXPECT_EQ(mib_get_pose(c, nullptr, translations.data()), MIB_ERROR_ARGUMENT);
  mib_destroy(c);
}

}  // namespace
}  // namespace mib
