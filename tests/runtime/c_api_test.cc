// The C API on a random model of the test biped: the whole cycle and every error path.
#include <gtest/gtest.h>

#include <cmath>
#include <unistd.h>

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
