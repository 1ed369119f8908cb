// The residual interpolation model (runtime/delta_model.h): its file round trip and the errors a
// damaged or mismatched file gives, the network's pass, and mirror averaging
// (runtime/delta_mirror_average.h).
#include "mib/runtime/delta_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "../core/test_clips.h"
#include "mib/core/crc32.h"
#include "mib/core/mirror.h"
#include "mib/core/pose_interpolation.h"
#include "mib/runtime/delta_mirror_average.h"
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
  DeltaNetwork network;
  network.input_mean = Eigen::VectorXf::Zero(in);
  network.input_std = Eigen::VectorXf::Ones(in);
  network.layers.push_back({random(16, in), random(16, 1).col(0)});
  network.layers.push_back({last_scale * random(out, 16), last_scale * random(out, 1).col(0)});
  network.output_scale = Eigen::VectorXf::Constant(out, 0.5f);
  model.networks.push_back(std::move(network));
  model.metadata_json = R"({"trainer":"test"})";
  return model;
}

// `bytes` (a serialised model, edited) with its file size and checksum made right again.
std::vector<uint8_t> resealed(std::vector<uint8_t> bytes) {
  const uint64_t size = bytes.size();
  for (int i = 0; i < 8; ++i)
    bytes[12 + static_cast<size_t>(i)] = static_cast<uint8_t>(size >> (8 * i));
  const uint32_t crc = crc32(bytes.data(), bytes.size() - 4);
  for (int i = 0; i < 4; ++i)
    bytes[bytes.size() - 4 + static_cast<size_t>(i)] = static_cast<uint8_t>(crc >> (8 * i));
  return bytes;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// What parsing `bytes` with each (offset, value) of `edits` applied and resealed says; empty
// when it parses.
std::string error_after_edits(std::vector<uint8_t> bytes,
                              std::initializer_list<std::pair<size_t, uint8_t>> edits,
                              const std::string& name) {
  for (const auto& [offset, value] : edits) bytes[offset] = value;
  bytes = resealed(std::move(bytes));
  DeltaModel model;
  std::string error;
  return parse_delta_model(bytes.data(), bytes.size(), name, &model, &error) ? "" : error;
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
  ASSERT_EQ(read.networks.size(), 1u);
  ASSERT_EQ(read.networks[0].layers.size(), 2u);
  EXPECT_EQ(read.networks[0].layers[1].weight, model.networks[0].layers[1].weight);
  EXPECT_EQ(read.networks[0].output_scale, model.networks[0].output_scale);
  EXPECT_EQ(read.weight_precision, WeightPrecision::kFloat32);
  EXPECT_EQ(read.metadata_json, model.metadata_json);
  EXPECT_FALSE(read.shape.global_positions);

  const DeltaModel with_positions = random_model(test::make_biped(), 1.0f, 4, true);
  ASSERT_TRUE(write_delta_model(path, with_positions, &error)) << error;
  ASSERT_TRUE(read_delta_model(path, &read, &error)) << error;
  EXPECT_TRUE(read.shape.global_positions);
  EXPECT_EQ(read.networks[0].layers[0].weight, with_positions.networks[0].layers[0].weight);
}

// Version 1 files (session 15's, before the input flags) still load, as models without
// global positions, and version 2 files (before the weight encoding and the network count) as one
// float32 network; unknown flags and encodings are refused.
TEST_F(DeltaModelFile, OlderVersionsLoadAndUnknownFieldsAreRefused) {
  const DeltaModel model = random_model(test::make_biped(), 1.0f);
  const std::vector<uint8_t> v3 = serialize_delta_model(model);
  const size_t flags = 8 + 4 + 8 + 5 * 4 + 8;  // header, five counts, the length unit
  const size_t encoding = flags + 4;           // then the network count, then the joints
  auto older = [&](uint8_t version, size_t from) {
    std::vector<uint8_t> bytes = v3;
    bytes.erase(bytes.begin() + static_cast<std::ptrdiff_t>(from),
                bytes.begin() + static_cast<std::ptrdiff_t>(encoding + 8));
    bytes[8] = version;
    return resealed(bytes);
  };
  DeltaModel read;
  std::string error;
  for (const auto& [version, bytes] : {std::pair{1, older(1, flags)}, {2, older(2, encoding)}}) {
    ASSERT_TRUE(parse_delta_model(bytes.data(), bytes.size(), "old.mibdelta", &read, &error))
        << version << ": " << error;
    EXPECT_FALSE(read.shape.global_positions);
    ASSERT_EQ(read.networks.size(), 1u);
    EXPECT_EQ(read.networks[0].layers[0].weight, model.networks[0].layers[0].weight);
  }

  EXPECT_PRED2(contains, error_after_edits(v3, {{flags, 6}}, "new.mibdelta"),
               "new.mibdelta: unknown input flags 6");
  EXPECT_PRED2(contains, error_after_edits(v3, {{encoding, 4}}, "new.mibdelta"),
               "unknown weight encoding 4");
  EXPECT_PRED2(contains, error_after_edits(v3, {{encoding + 4, 0}}, "new.mibdelta"),
               "network count 0");
}

// Narrow weights: 16 bits (half the file) or int8 (the first layer float16, the others a quarter),
// the weights rounded once (as round_delta_weights does in memory), the corrections nearly the
// same.
TEST_F(DeltaModelFile, NarrowWeightsRoundOnce) {
  const DeltaModel model = random_model(test::make_biped(), 1.0f, 8, true);
  const double full_size = static_cast<double>(serialize_delta_model(model).size());
  const Clip clip = test::make_random_clip(test::make_biped(), 30);
  const DeltaRequest request{std::span<const Pose>(clip.frames.data(), 5), &clip.frames[16], 11};
  const auto full = DeltaInterpolator(model).in_between({&request, 1})[0];
  struct Case {
    WeightPrecision precision;
    double size_ratio;    // of the file against float32's, at most
    float weight_error;   // relative to the matrix's largest weight, at most
    double output_error;  // relative to the correction, at most
  };
  for (const Case& c : {Case{WeightPrecision::kFloat16, 0.65, 1e-3f, 3e-3},
                        Case{WeightPrecision::kBFloat16, 0.65, 8e-3f, 3e-2},
                        Case{WeightPrecision::kInt8, 0.55, 4.0f / 1000, 3e-2}}) {
    SCOPED_TRACE(precision_name(c.precision));
    DeltaModel narrow = model;
    narrow.weight_precision = c.precision;
    const std::string path = (dir_ / "narrow.mibdelta").string();
    std::string error;
    ASSERT_TRUE(write_delta_model(path, narrow, &error)) << error;
    EXPECT_LT(static_cast<double>(std::filesystem::file_size(path)), c.size_ratio * full_size);
    DeltaModel read;
    ASSERT_TRUE(read_delta_model(path, &read, &error)) << error;
    EXPECT_EQ(read.weight_precision, c.precision);
    const Eigen::MatrixXf& original = model.networks[0].layers[1].weight;
    const Eigen::MatrixXf& rounded = read.networks[0].layers[1].weight;
    EXPECT_GT((rounded - original).cwiseAbs().maxCoeff(), 0.0f);
    EXPECT_LE((rounded - original).cwiseAbs().maxCoeff(),
              c.weight_error * original.cwiseAbs().maxCoeff());
    EXPECT_EQ(read.networks[0].layers[1].bias, model.networks[0].layers[1].bias);
    // What reading gives is what rounding in memory gives, and written again it is exact.
    DeltaModel in_memory = model;
    round_delta_weights(c.precision, &in_memory);
    EXPECT_EQ(in_memory.networks[0].layers[0].weight, read.networks[0].layers[0].weight);
    EXPECT_EQ(in_memory.networks[0].layers[1].weight, rounded);
    if (c.precision == WeightPrecision::kInt8) {
      DeltaModel as_float16 = model;
      round_delta_weights(WeightPrecision::kFloat16, &as_float16);
      EXPECT_EQ(as_float16.networks[0].layers[0].weight, read.networks[0].layers[0].weight);
    }
    ASSERT_TRUE(write_delta_model(path, read, &error)) << error;
    DeltaModel again;
    ASSERT_TRUE(read_delta_model(path, &again, &error)) << error;
    EXPECT_EQ(again.networks[0].layers[1].weight, rounded);

    const auto from_narrow = DeltaInterpolator(read).in_between({&request, 1})[0];
    for (size_t f = 0; f < full.size(); ++f) {
      const Pose plain =
          interpolate_pose(clip.frames[4], clip.frames[16], static_cast<double>(f + 1) / 12.0);
      const double correction = (full[f].translations[0] - plain.translations[0]).norm();
      EXPECT_LT((full[f].translations[0] - from_narrow[f].translations[0]).norm(),
                c.output_error * correction)
          << f << " of a correction of " << correction;
    }
  }
  DeltaModel huge = model;
  huge.weight_precision = WeightPrecision::kFloat16;
  huge.networks[0].layers[0].weight(0, 0) = 1e5f;
  std::string error;
  const std::string path = (dir_ / "huge.mibdelta").string();
  EXPECT_FALSE(write_delta_model(path, huge, &error));
  EXPECT_NE(error.find("float16"), std::string::npos) << error;
  // int8's first layer is float16 too; the others have no such limit (each row has its range).
  huge.weight_precision = WeightPrecision::kInt8;
  EXPECT_FALSE(write_delta_model(path, huge, &error));
  EXPECT_NE(error.find("layer 0: weights beyond float16's range"), std::string::npos) << error;
  huge = model;
  huge.weight_precision = WeightPrecision::kInt8;
  huge.networks[0].layers[1].weight(0, 0) = 1e5f;
  EXPECT_TRUE(write_delta_model(path, huge, &error)) << error;
}

// int8 files: a code of -128 or a row range that is negative or not finite is refused by name.
TEST_F(DeltaModelFile, BadInt8WeightsAreRefused) {
  DeltaModel model = random_model(test::make_biped(), 1.0f, 8, true);
  model.weight_precision = WeightPrecision::kInt8;
  const std::vector<uint8_t> good = serialize_delta_model(model);
  DeltaModel read;
  std::string error;
  ASSERT_TRUE(parse_delta_model(good.data(), good.size(), "q.mibdelta", &read, &error)) << error;
  // The second layer's first code: after the header, the joints, the first network's
  // normalisation, its layer count and its first layer (rows, columns, float16 weights, bias).
  const size_t in = static_cast<size_t>(model.shape.input_size());
  size_t joints = 0;
  for (const std::string& name : model.joint_names) joints += 4 + name.size() + 4;
  const Eigen::MatrixXf& first = model.networks[0].layers[0].weight;
  const size_t first_layer = 8 + 2 * first.size() + 4 + 4 * static_cast<size_t>(first.rows());
  const size_t first_code =
      8 + 4 + 8 + 5 * 4 + 8 + 4 + 4 + 4 + joints + 2 * (4 + 4 * in) + 4 + first_layer + 8;
  const Eigen::MatrixXf& second = model.networks[0].layers[1].weight;
  const size_t first_range = first_code + static_cast<size_t>(second.size());
  EXPECT_PRED2(contains, error_after_edits(good, {{first_code, 0x80}}, "q.mibdelta"),
               "q.mibdelta: layer 1 has the int8 code -128");
  // The first range's sign and exponent bits all set: a negative NaN.
  EXPECT_PRED2(contains,
               error_after_edits(good, {{first_range + 3, 0xff}, {first_range + 2, 0xff}}, "q"),
               "layer 1 row 0 has the range");
}

// An ensemble's correction is the mean of its networks': with a network that corrects nothing,
// half of the other's (the root translation is linear in the correction).
TEST(DeltaEnsemble, AveragesTheCorrectionsOfItsNetworks) {
  const Skeleton skeleton = test::make_biped();
  const DeltaModel a = random_model(skeleton, 1.0f, 5, true);
  const DeltaModel zero = random_model(skeleton, 0.0f, 6, true);
  DeltaModel both;
  std::string error;
  ASSERT_TRUE(combine_delta_models({a, zero}, &both, &error)) << error;
  ASSERT_EQ(both.networks.size(), 2u);
  EXPECT_NE(both.metadata_json.find(R"({"ensemble":[{"trainer":"test"},{"trainer":"test"}]})"),
            std::string::npos)
      << both.metadata_json;
  const Clip clip = test::make_random_clip(skeleton, 30);
  const DeltaRequest request{std::span<const Pose>(clip.frames.data(), 5), &clip.frames[16], 11};
  const auto of_a = DeltaInterpolator(a).in_between({&request, 1})[0];
  const auto of_both = DeltaInterpolator(both).in_between({&request, 1})[0];
  for (int k = 1; k <= 11; ++k) {
    const Pose plain = interpolate_pose(clip.frames[4], clip.frames[16], k / 12.0);
    const Vec3 expected =
        0.5 * (of_a[static_cast<size_t>(k - 1)].translations[0] + plain.translations[0]);
    EXPECT_LT((of_both[static_cast<size_t>(k - 1)].translations[0] - expected).norm(), 1e-4) << k;
  }
  EXPECT_GT((of_a[5].translations[0] - of_both[5].translations[0]).norm(), 1e-3);
}

TEST(DeltaEnsemble, RefusesMembersOfOtherWindowsOrSkeletons) {
  const Skeleton skeleton = test::make_biped();
  const DeltaModel a = random_model(skeleton, 1.0f);
  DeltaModel other_windows = random_model(skeleton, 1.0f, 4, true);
  DeltaModel out;
  std::string error;
  EXPECT_FALSE(combine_delta_models({a, other_windows}, &out, &error));
  EXPECT_NE(error.find("model 2 reads or writes other windows"), std::string::npos) << error;
  DeltaModel other_skeleton = random_model(skeleton, 1.0f);
  other_skeleton.joint_names[2] = "Neck";
  EXPECT_FALSE(combine_delta_models({a, other_skeleton}, &out, &error));
  EXPECT_NE(error.find("model 2 has another skeleton"), std::string::npos) << error;
  EXPECT_FALSE(combine_delta_models({}, &out, &error));
  EXPECT_FALSE(combine_delta_models(std::vector<DeltaModel>(17, a), &out, &error));
  EXPECT_NE(error.find("17 networks"), std::string::npos) << error;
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
  broken.networks[0].output_scale.resize(3);
  EXPECT_FALSE(write_delta_model(path, broken, &error));
  EXPECT_NE(error.find("output scale"), std::string::npos) << error;
  EXPECT_EQ(std::filesystem::file_size(path), size);
  broken = random_model(test::make_biped(), 1.0f);
  broken.networks[0].input_std[4] = 0.0f;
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

// The largest difference of two gaps' root translations (relative to the skeleton's size) and
// local rotations (as quaternion distance, either sign).
double gap_difference(const std::vector<Pose>& a, const std::vector<Pose>& b) {
  double worst = 0.0;
  for (size_t f = 0; f < a.size(); ++f) {
    worst = std::max(worst, (a[f].translations[0] - b[f].translations[0]).norm() / 100.0);
    for (int j = 0; j < a[f].num_joints(); ++j) {
      const double dot = std::abs(a[f].rotations[j].dot(b[f].rotations[j]));
      worst = std::max(worst, 1.0 - std::min(1.0, dot));
    }
  }
  return worst;
}

// Averaging an answer with the mirror image of the mirrored window's answer makes the
// in-betweening mirror-symmetric: the mirrored window gets the mirror image of the answer, which
// one pass of a network does not give.
TEST(DeltaMirrorAverage, IsSymmetricWhereOnePassIsNot) {
  const Clip clip = test::make_random_clip(test::make_biped(), 40, 11);
  const MirrorMap map = mirror_map_from_names(clip.skeleton);
  const Clip mirrored = mirror_clip(clip, map);
  const DeltaInterpolator network(random_model(clip.skeleton, 1.0f, 5, true));
  const DeltaMirrorAverage average(network, clip.skeleton, map);
  auto request = [](const Clip& c) {
    return DeltaRequest{std::span<const Pose>(c.frames.data() + 4, 5), &c.frames[20], 11};
  };
  const DeltaRequest original = request(clip), reflected = request(mirrored);
  auto mirrored_back = [&](const std::vector<Pose>& poses) {
    Clip gap;
    gap.skeleton = clip.skeleton;
    gap.frames = poses;
    return mirror_clip(gap, map).frames;
  };
  const std::vector<Pose> averaged = average.in_between({&original, 1})[0];
  const std::vector<Pose> averaged_of_mirror = average.in_between({&reflected, 1})[0];
  ASSERT_EQ(averaged.size(), 11u);
  EXPECT_LT(gap_difference(mirrored_back(averaged_of_mirror), averaged), 1e-9);
  const std::vector<Pose> one_pass = network.in_between({&original, 1})[0];
  const std::vector<Pose> one_pass_of_mirror = network.in_between({&reflected, 1})[0];
  EXPECT_GT(gap_difference(mirrored_back(one_pass_of_mirror), one_pass), 1e-4);
  // The average lies between the two passes: not either one of them.
  EXPECT_GT(gap_difference(averaged, one_pass), 1e-5);
}

TEST(DeltaMirrorAverage, AZeroCorrectionIsStillTheInterpolation) {
  const Clip clip = test::make_random_clip(test::make_biped(), 30);
  const DeltaInterpolator network(random_model(clip.skeleton, 0.0f));
  const DeltaMirrorAverage average(network, clip.skeleton, mirror_map_from_names(clip.skeleton));
  const DeltaRequest request{std::span<const Pose>(clip.frames.data(), 5), &clip.frames[14], 9};
  const std::vector<Pose> out = average.in_between({&request, 1})[0];
  std::vector<Pose> expected;
  for (int k = 1; k <= 9; ++k)
    expected.push_back(interpolate_pose(clip.frames[4], clip.frames[14], k / 10.0));
  EXPECT_LT(gap_difference(out, expected), 1e-9);
}

TEST(DeltaMirrorAverage, RefusesAMapOrSkeletonThatIsNotTheModels) {
  const Clip clip = test::make_random_clip(test::make_biped(), 30);
  const DeltaInterpolator network(random_model(clip.skeleton, 1.0f));
  MirrorMap map = mirror_map_from_names(clip.skeleton);
  MirrorMap broken = map;
  broken[1] = broken[2] == 2 ? 3 : 2;  // joint 1 paired with a joint that is not paired back
  try {
    DeltaMirrorAverage average(network, clip.skeleton, broken);
    ADD_FAILURE() << "a map that is not an involution was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not pair"), std::string::npos) << e.what();
  }
  Skeleton other = clip.skeleton;
  other.mutable_joint(2).name = "Neck";
  EXPECT_THROW(DeltaMirrorAverage(network, other, map), std::invalid_argument);
  const DeltaMirrorAverage average(network, clip.skeleton, map);
  const DeltaRequest too_long{std::span<const Pose>(clip.frames.data(), 3), &clip.frames[29], 20};
  EXPECT_THROW(average.in_between({&too_long, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace mib
