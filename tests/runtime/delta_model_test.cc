// The residual interpolation model (runtime/delta_model.h): its file round trip and the errors a
// damaged or mismatched file gives, and the network's pass.
#include "mib/runtime/delta_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "../core/test_clips.h"
#include "mib/core/crc32.h"
#include "mib/core/pose_interpolation.h"
#include "test_support.h"

namespace mib {
namespace {

// A small model for `skeleton` with random weights (the last layer scaled by `last_scale`).
DeltaModel random_model(const Skeleton& skeleton, float last_scale, unsigned seed = 3,
                        bool global_positions = false) {
  DeltaModel model;
  model.shape.num_joints = skeleton.num_joints();
  model.shape.global_positions = global_positions;
  model.shape.context_frames = 3;
  model.shape.control_points = 4;
  model.shape.min_length = 2;
  model.shape.max_length = 12;
  model.shape.length_unit = 90.0;
  for (const Joint& joint : skeleton.joints()) {
    model.joint_names.push_back(joint.name);
    model.parents.push_back(joint.parent);
  }
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 0.1f);
  auto random = [&](Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXf m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
    return m;
  };
  const int in = model.shape.input_size(), out = model.shape.output_size();
  model.input_mean = Eigen::VectorXf::Zero(in);
  model.input_std = Eigen::VectorXf::Ones(in);
  model.layers.push_back({random(16, in), random(16, 1).col(0)});
  model.layers.push_back({last_scale * random(out, 16), last_scale * random(out, 1).col(0)});
  model.output_scale = Eigen::VectorXf::Constant(out, 0.5f);
  model.metadata_json = R"({"trainer":"test"})";
  return model;
}

class DeltaModelFile : public test::ScratchDirTest {};

TEST_F(DeltaModelFile, RoundTripsExactly) {
  const DeltaModel model = random_model(test::make_biped(), 1.0f);
  const std::string path = (dir_ / "m.mibdelta").string();
  std::string error;
  ASSERT_TRUE(write_delta_model(path, model, &error)) << error;
  EXPECT_EQ(entries(), 1);  // no partial file left behind
  DeltaModel read;
  ASSERT_TRUE(read_delta_model(path, &read, &error)) << error;
  EXPECT_EQ(read.joint_names, model.joint_names);
  EXPECT_EQ(read.parents, model.parents);
  EXPECT_EQ(read.shape.max_length, 12);
  EXPECT_DOUBLE_EQ(read.shape.length_unit, 90.0);
  ASSERT_EQ(read.layers.size(), 2u);
  EXPECT_EQ(read.layers[1].weight, model.layers[1].weight);
  EXPECT_EQ(read.output_scale, model.output_scale);
  EXPECT_EQ(read.metadata_json, model.metadata_json);
  EXPECT_FALSE(read.shape.global_positions);

  const DeltaModel with_positions = random_model(test::make_biped(), 1.0f, 4, true);
  ASSERT_TRUE(write_delta_model(path, with_positions, &error)) << error;
  ASSERT_TRUE(read_delta_model(path, &read, &error)) << error;
  EXPECT_TRUE(read.shape.global_positions);
  EXPECT_EQ(read.layers[0].weight, with_positions.layers[0].weight);
}

// Version 1 files (session 15's, before the input flags) still load, as models without
// global positions; unknown flags are refused.
TEST_F(DeltaModelFile, VersionOneFilesLoadAndUnknownFlagsAreRefused) {
  const DeltaModel model = random_model(test::make_biped(), 1.0f);
  const std::vector<uint8_t> v2 = serialize_delta_model(model);
  const size_t flags = 8 + 4 + 8 + 5 * 4 + 8;  // header, five counts, the length unit
  auto resealed = [](std::vector<uint8_t> bytes) {
    const uint64_t size = bytes.size();
    for (int i = 0; i < 8; ++i)
      bytes[12 + static_cast<size_t>(i)] = static_cast<uint8_t>(size >> (8 * i));
    const uint32_t crc = crc32(bytes.data(), bytes.size() - 4);
    for (int i = 0; i < 4; ++i)
      bytes[bytes.size() - 4 + static_cast<size_t>(i)] = static_cast<uint8_t>(crc >> (8 * i));
    return bytes;
  };
  std::vector<uint8_t> v1 = v2;
  v1.erase(v1.begin() + static_cast<std::ptrdiff_t>(flags),
           v1.begin() + static_cast<std::ptrdiff_t>(flags + 4));
  v1[8] = 1;
  v1 = resealed(v1);
  DeltaModel read;
  std::string error;
  ASSERT_TRUE(parse_delta_model(v1.data(), v1.size(), "old.mibdelta", &read, &error)) << error;
  EXPECT_FALSE(read.shape.global_positions);
  EXPECT_EQ(read.layers[0].weight, model.layers[0].weight);

  std::vector<uint8_t> unknown = v2;
  unknown[flags] = 6;
  unknown = resealed(unknown);
  EXPECT_FALSE(parse_delta_model(unknown.data(), unknown.size(), "new.mibdelta", &read, &error));
  EXPECT_NE(error.find("new.mibdelta: unknown input flags 6"), std::string::npos) << error;
}

TEST_F(DeltaModelFile, DamagedFilesAreRefusedWithTheirName) {
  const std::vector<uint8_t> bytes = serialize_delta_model(random_model(test::make_biped(), 1.0f));
  DeltaModel model;
  std::string error;
  std::vector<uint8_t> flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  EXPECT_FALSE(parse_delta_model(flipped.data(), flipped.size(), "m.mibdelta", &model, &error));
  EXPECT_NE(error.find("m.mibdelta: checksum mismatch"), std::string::npos) << error;
  EXPECT_FALSE(parse_delta_model(bytes.data(), bytes.size() - 9, "m.mibdelta", &model, &error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  const std::string text = "MIBMODEL and more bytes than a header";
  EXPECT_FALSE(parse_delta_model(reinterpret_cast<const uint8_t*>(text.data()), text.size(),
                                 "other.mib", &model, &error));
  EXPECT_NE(error.find("not a mib residual interpolation model"), std::string::npos) << error;
  EXPECT_FALSE(read_delta_model((dir_ / "missing.mibdelta").string(), &model, &error));
  EXPECT_NE(error.find("missing.mibdelta: cannot open"), std::string::npos) << error;
}

TEST_F(DeltaModelFile, AnInconsistentModelIsNotWrittenAndTheOldFileStays) {
  const std::string path = (dir_ / "m.mibdelta").string();
  std::string error;
  ASSERT_TRUE(write_delta_model(path, random_model(test::make_biped(), 1.0f), &error));
  const auto size = std::filesystem::file_size(path);
  DeltaModel broken = random_model(test::make_biped(), 1.0f);
  broken.output_scale.resize(3);
  EXPECT_FALSE(write_delta_model(path, broken, &error));
  EXPECT_NE(error.find("output scale"), std::string::npos) << error;
  EXPECT_EQ(std::filesystem::file_size(path), size);
  broken = random_model(test::make_biped(), 1.0f);
  broken.input_std[4] = 0.0f;
  EXPECT_NE(validate_delta_model(broken).find("normalisation"), std::string::npos);
  broken = random_model(test::make_biped(), 1.0f);
  broken.parents[3] = 7;
  EXPECT_NE(validate_delta_model(broken).find("joint 3"), std::string::npos);
}

TEST(DeltaInterpolator, AZeroCorrectionIsTheInterpolation) {
  const Clip clip = test::make_random_clip(test::make_biped(), 30);
  const DeltaInterpolator network(random_model(clip.skeleton, 0.0f));
  const DeltaRequest request{std::span<const Pose>(clip.frames.data(), 5), &clip.frames[14], 9};
  const std::vector<std::vector<Pose>> out = network.in_between({&request, 1});
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].size(), 9u);
  for (int k = 1; k <= 9; ++k) {
    const Pose expected = interpolate_pose(clip.frames[4], clip.frames[14], k / 10.0);
    for (int j = 0; j < expected.num_joints(); ++j) {
      EXPECT_TRUE(out[0][static_cast<size_t>(k - 1)].rotations[j].coeffs().isApprox(
          expected.rotations[j].coeffs(), 1e-6));
    }
  }
}

TEST(DeltaInterpolator, ABatchGivesWhatEachRequestAloneGives) {
  const Clip clip = test::make_random_clip(test::make_biped(), 40);
  const DeltaInterpolator network(random_model(clip.skeleton, 1.0f));
  const std::vector<DeltaRequest> requests = {
      {std::span<const Pose>(clip.frames.data(), 3), &clip.frames[8], 5},
      {std::span<const Pose>(clip.frames.data() + 10, 6), &clip.frames[28], 12},
  };
  const auto together = network.in_between(requests);
  for (size_t i = 0; i < requests.size(); ++i) {
    const auto alone = network.in_between({&requests[i], 1});
    ASSERT_EQ(alone[0].size(), together[i].size());
    for (size_t f = 0; f < alone[0].size(); ++f) {
      EXPECT_TRUE(alone[0][f].translations[0].isApprox(together[i][f].translations[0], 1e-5));
    }
  }
  // A real correction moves the poses off the interpolation.
  const Pose middle = interpolate_pose(clip.frames[2], clip.frames[8], 0.5);
  EXPECT_GT((together[0][2].translations[0] - middle.translations[0]).norm(), 1e-3);
}

TEST(DeltaInterpolator, RequestsItCannotServeSayWhy) {
  const Clip clip = test::make_random_clip(test::make_biped(), 40);
  const DeltaInterpolator network(random_model(clip.skeleton, 1.0f));
  EXPECT_NE(network.check({std::span<const Pose>(clip.frames.data(), 2), &clip.frames[9], 5})
                .find("reads 3 poses"),
            std::string::npos);
  EXPECT_NE(network.check({std::span<const Pose>(clip.frames.data(), 3), &clip.frames[30], 13})
                .find("trained on 2 to 12"),
            std::string::npos);
  EXPECT_NE(network.check({std::span<const Pose>(clip.frames.data(), 3), nullptr, 5}).find("key"),
            std::string::npos);
  const DeltaRequest too_long{std::span<const Pose>(clip.frames.data(), 3), &clip.frames[30], 20};
  EXPECT_THROW(network.in_between({&too_long, 1}), std::invalid_argument);
  Skeleton other = clip.skeleton;
  other.mutable_joint(2).name = "Neck";
  EXPECT_NE(delta_skeleton_mismatch(network.model(), other).find("joint 2 is Neck"),
            std::string::npos);
  EXPECT_EQ(delta_skeleton_mismatch(network.model(), clip.skeleton), "");
}

}  // namespace
}  // namespace mib
