// The model file: round trips in every precision and rejection of damaged files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "mib/core/crc32.h"
#include "mib/runtime/model.h"
#include "runtime/model_test_support.h"

namespace mib {
namespace {

namespace fs = std::filesystem;

class ModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Parameterised tests are named "Name/param": one folder, not a folder inside another.
    std::string name = testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = fs::path(testing::TempDir()) /
           ("mib_model_file_test_" + std::to_string(getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  std::vector<uint8_t> write_bytes(const RuntimeModel& model, WeightPrecision precision) {
    std::string error;
    const std::string file = path("model.mib");
    EXPECT_TRUE(write_model(file, model, precision, &error)) << error;
    std::ifstream in(file, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
  }

  fs::path dir_;
};

void expect_bits_equal(const float* a, const float* b, Eigen::Index n, const std::string& what) {
  EXPECT_EQ(std::memcmp(a, b, static_cast<size_t>(n) * sizeof(float)), 0) << what;
}

void expect_dense_equal(const DenseLayer& a, const DenseLayer& b, const std::string& what) {
  ASSERT_EQ(a.weight.rows(), b.weight.rows()) << what;
  ASSERT_EQ(a.weight.cols(), b.weight.cols()) << what;
  ASSERT_EQ(a.bias.size(), b.bias.size()) << what;
  expect_bits_equal(a.weight.data(), b.weight.data(), a.weight.size(), what + " weight");
  expect_bits_equal(a.bias.data(), b.bias.data(), a.bias.size(), what + " bias");
}

void expect_vectors_equal(const Eigen::VectorXf& a, const Eigen::VectorXf& b,
                          const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  expect_bits_equal(a.data(), b.data(), a.size(), what);
}

// Every field, floats bit for bit.
void expect_models_equal(const RuntimeModel& a, const RuntimeModel& b) {
  EXPECT_EQ(a.posture_residual, b.posture_residual);
  ASSERT_EQ(a.skeleton.num_joints(), b.skeleton.num_joints());
  for (int j = 0; j < a.skeleton.num_joints(); ++j) {
    const Joint& ja = a.skeleton.joint(j);
    const Joint& jb = b.skeleton.joint(j);
    EXPECT_EQ(ja.name, jb.name);
    EXPECT_EQ(ja.parent, jb.parent);
    EXPECT_EQ(ja.offset, jb.offset);
    EXPECT_EQ(ja.end_site, jb.end_site);
    EXPECT_EQ(ja.channels, jb.channels);
  }
  const SkeletonProfile& pa = a.profile;
  const SkeletonProfile& pb = b.profile;
  EXPECT_EQ(pa.name, pb.name);
  EXPECT_EQ(pa.root_bone, pb.root_bone);
  EXPECT_EQ(pa.facing, pb.facing);
  EXPECT_EQ(pa.left_hip, pb.left_hip);
  EXPECT_EQ(pa.right_hip, pb.right_hip);
  EXPECT_EQ(pa.left_shoulder, pb.left_shoulder);
  EXPECT_EQ(pa.right_shoulder, pb.right_shoulder);
  EXPECT_EQ(pa.neck, pb.neck);
  ASSERT_EQ(pa.contacts.size(), pb.contacts.size());
  for (size_t c = 0; c < pa.contacts.size(); ++c) {
    EXPECT_EQ(pa.contacts[c].bone, pb.contacts[c].bone);
    EXPECT_EQ(pa.contacts[c].end_site, pb.contacts[c].end_site);
    EXPECT_EQ(pa.contacts[c].height_threshold, pb.contacts[c].height_threshold);
    EXPECT_EQ(pa.contacts[c].velocity_threshold, pb.contacts[c].velocity_threshold);
  }
  EXPECT_EQ(pa.mirror_pairs, pb.mirror_pairs);
  EXPECT_EQ(pa.mirror_axis, pb.mirror_axis);
  EXPECT_EQ(pa.unit_scale, pb.unit_scale);
  EXPECT_EQ(pa.frame_rate, pb.frame_rate);
  EXPECT_EQ(a.dims, b.dims);
  EXPECT_EQ(a.bones, b.bones);
  EXPECT_EQ(a.bone_joints, b.bone_joints);
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_EQ(a.style_labels, b.style_labels);
  EXPECT_EQ(a.precision, b.precision);
  EXPECT_EQ(a.metadata_json, b.metadata_json);
  const MoeWeights& wa = a.weights;
  const MoeWeights& wb = b.weights;
  EXPECT_EQ(wa.gating_inputs, wb.gating_inputs);
  EXPECT_EQ(wa.main_inputs, wb.main_inputs);
  expect_vectors_equal(wa.input_mean, wb.input_mean, "input mean");
  expect_vectors_equal(wa.input_std, wb.input_std, "input std");
  expect_vectors_equal(wa.output_mean, wb.output_mean, "output mean");
  expect_vectors_equal(wa.output_std, wb.output_std, "output std");
  ASSERT_EQ(wa.gating.size(), wb.gating.size());
  for (size_t l = 0; l < wa.gating.size(); ++l) {
    expect_dense_equal(wa.gating[l], wb.gating[l], "gating " + std::to_string(l));
  }
  ASSERT_EQ(wa.main.size(), wb.main.size());
  for (size_t l = 0; l < wa.main.size(); ++l) {
    ASSERT_EQ(wa.main[l].experts.size(), wb.main[l].experts.size());
    for (size_t e = 0; e < wa.main[l].experts.size(); ++e) {
      expect_dense_equal(wa.main[l].experts[e], wb.main[l].experts[e],
                         "main " + std::to_string(l) + " expert " + std::to_string(e));
    }
  }
}

// Rewrites the CRC-32 trailer after a deliberate change, so that the structural checks behind it
// are what rejects the file.
void fix_checksum(std::vector<uint8_t>* bytes) {
  const size_t body = bytes->size() - 4;
  const uint32_t crc = crc32(bytes->data(), body);
  for (int i = 0; i < 4; ++i) (*bytes)[body + i] = static_cast<uint8_t>(crc >> (8 * i));
}

bool parses(const std::vector<uint8_t>& bytes, std::string* error) {
  RuntimeModel model;
  return parse_model(bytes.data(), bytes.size(), "m.mib", &model, error);
}

// A small model so that corrupting every byte stays fast.
RuntimeModel small_model() {
  test::TestModelShape shape;
  shape.experts = 2;
  shape.hidden = 3;
  shape.gating_hidden = 2;
  return test::make_test_model(shape, 7);
}

TEST_F(ModelFileTest, Float32RoundTripIsBitIdentical) {
  const RuntimeModel model = test::make_test_model({}, 3);
  std::string error;
  ASSERT_TRUE(write_model(path("m.mib"), model, WeightPrecision::kFloat32, &error)) << error;
  RuntimeModel read;
  ASSERT_TRUE(read_model(path("m.mib"), &read, &error)) << error;
  expect_models_equal(model, read);
  EXPECT_TRUE(error.empty());
}

// A residual-posture model needs version 2's output flags; it reads back with the flag, and a
// flag bit this build does not know is an error rather than a misread model.
TEST_F(ModelFileTest, PostureResidualNeedsVersionTwo) {
  RuntimeModel model = small_model();
  model.posture_residual = true;
  std::vector<uint8_t> bytes = write_bytes(model, WeightPrecision::kFloat32);
  EXPECT_EQ(bytes[8], 2);
  std::string error;
  RuntimeModel read;
  ASSERT_TRUE(parse_model(bytes.data(), bytes.size(), "m.mib", &read, &error)) << error;
  EXPECT_TRUE(read.posture_residual);
  expect_models_equal(model, read);
  const std::vector<uint8_t> plain = write_bytes(small_model(), WeightPrecision::kFloat32);
  EXPECT_EQ(bytes.size(), plain.size() + 4);
  ASSERT_TRUE(parse_model(plain.data(), plain.size(), "m.mib", &read, &error)) << error;
  EXPECT_FALSE(read.posture_residual);
  // The flags are the 4 bytes version 2 inserts: where the rest equals the version 1 file.
  size_t flags = 0;
  for (size_t i = 24; i + 8 <= plain.size() && flags == 0; ++i) {
    if (std::equal(bytes.begin() + 24, bytes.begin() + static_cast<std::ptrdiff_t>(i),
                   plain.begin() + 24) &&
        std::equal(bytes.begin() + static_cast<std::ptrdiff_t>(i + 4), bytes.end() - 4,
                   plain.begin() + static_cast<std::ptrdiff_t>(i))) {
      flags = i;
    }
  }
  ASSERT_GT(flags, 0u);
  EXPECT_EQ(bytes[flags], 1);
  bytes[flags] = 3;  // bit 1 is unknown
  fix_checksum(&bytes);
  EXPECT_FALSE(parses(bytes, &error));
  EXPECT_NE(error.find("output flags 3"), std::string::npos) << error;
}

TEST_F(ModelFileTest, SingleExpertRoundTrip) {
  test::TestModelShape shape;
  shape.experts = 1;
  shape.dims.phase_channels = 0;
  shape.dims.styles = 2;
  shape.dims.goal_outputs = false;
  const RuntimeModel model = test::make_test_model(shape, 5);
  ASSERT_EQ(validate_model(model), "");
  std::string error;
  ASSERT_TRUE(write_model(path("m.mib"), model, WeightPrecision::kFloat32, &error)) << error;
  RuntimeModel read;
  ASSERT_TRUE(read_model(path("m.mib"), &read, &error)) << error;
  expect_models_equal(model, read);
}

class PrecisionTest : public ModelFileTest,
                      public ::testing::WithParamInterface<WeightPrecision> {};

TEST_P(PrecisionTest, RoundTripEqualsRoundedModel) {
  const WeightPrecision precision = GetParam();
  const RuntimeModel model = test::make_test_model({}, 11);
  std::string error;
  ASSERT_TRUE(write_model(path("m.mib"), model, precision, &error)) << error;
  RuntimeModel read;
  ASSERT_TRUE(read_model(path("m.mib"), &read, &error)) << error;
  RuntimeModel rounded = model;
  round_weights(precision, &rounded);
  EXPECT_EQ(read.precision, precision);
  expect_models_equal(rounded, read);

  // Within half an ulp of the format (weights here are normal numbers in both formats); int8:
  // within half a step (the row's largest magnitude / 254), the largest one exact.
  const double half_ulp = precision == WeightPrecision::kFloat16    ? std::ldexp(1.0, -11)
                          : precision == WeightPrecision::kBFloat16 ? std::ldexp(1.0, -8)
                                                                    : 0.0;
  const Eigen::MatrixXf& original = model.weights.main[1].experts[2].weight;
  const Eigen::MatrixXf& stored = read.weights.main[1].experts[2].weight;
  for (Eigen::Index r = 0; r < original.rows(); ++r) {
    const double range = original.row(r).cwiseAbs().maxCoeff();
    if (precision == WeightPrecision::kInt8) {
      EXPECT_EQ(stored.row(r).cwiseAbs().maxCoeff(), range);
    }
    for (Eigen::Index c = 0; c < original.cols(); ++c) {
      const double w = original(r, c);
      const double bound = precision == WeightPrecision::kInt8 ? range / 254.0 * (1.0 + 1e-6)
                                                               : half_ulp * std::abs(w);
      EXPECT_LE(std::abs(stored(r, c) - w), bound) << r << " " << c;
    }
  }
  // Rounding twice changes nothing; writing the rounded model gives the same file.
  RuntimeModel twice = rounded;
  round_weights(precision, &twice);
  expect_models_equal(rounded, twice);
  EXPECT_EQ(write_bytes(model, precision), write_bytes(rounded, precision));
}

INSTANTIATE_TEST_SUITE_P(Precisions, PrecisionTest,
                         ::testing::Values(WeightPrecision::kFloat32, WeightPrecision::kFloat16,
                                           WeightPrecision::kBFloat16, WeightPrecision::kInt8),
                         [](const auto& param) {
                           return std::string(precision_name(param.param));
                         });

TEST_F(ModelFileTest, SixteenBitFilesAreAboutHalfTheSize) {
  const RuntimeModel model = test::make_test_model({}, 2);
  const size_t f32 = write_bytes(model, WeightPrecision::kFloat32).size();
  const size_t f16 = write_bytes(model, WeightPrecision::kFloat16).size();
  const size_t bf16 = write_bytes(model, WeightPrecision::kBFloat16).size();
  EXPECT_EQ(f16, bf16);
  EXPECT_LT(f16, f32 * 6 / 10);
  const size_t int8 = write_bytes(model, WeightPrecision::kInt8).size();
  EXPECT_LT(int8, f16 * 7 / 10);  // codes, plus a range per row
}

// The last layer's codes, ranges and bias sit just before the metadata and the checksum.
TEST_F(ModelFileTest, Int8CodesAndRangesAreChecked) {
  const RuntimeModel model = small_model();
  const std::vector<uint8_t> bytes = write_bytes(model, WeightPrecision::kInt8);
  const DenseLayer& last = model.weights.main.back().experts.back();
  const size_t rows = static_cast<size_t>(last.weight.rows());
  const size_t ranges = bytes.size() - 4 - 4 - model.metadata_json.size() - 8 * rows;
  const size_t codes = ranges - rows * static_cast<size_t>(last.weight.cols());
  float range = 0.0f;
  std::memcpy(&range, &bytes[ranges], sizeof(float));  // little-endian hosts (x86-64, arm64)
  EXPECT_EQ(range, last.weight.row(0).cwiseAbs().maxCoeff());
  std::string error;
  ASSERT_TRUE(parses(bytes, &error)) << error;

  std::vector<uint8_t> damaged = bytes;
  damaged[codes] = 0x80;
  fix_checksum(&damaged);
  EXPECT_FALSE(parses(damaged, &error));
  EXPECT_NE(error.find("has the int8 code -128"), std::string::npos) << error;
  for (float bad :
       {-1.0f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()}) {
    damaged = bytes;
    std::memcpy(&damaged[ranges], &bad, sizeof(float));
    fix_checksum(&damaged);
    EXPECT_FALSE(parses(damaged, &error));
    EXPECT_NE(error.find("row 0 has the range"), std::string::npos) << error;
  }
}

TEST_F(ModelFileTest, HeaderIsSelfDescribing) {
  const std::vector<uint8_t> bytes = write_bytes(small_model(), WeightPrecision::kBFloat16);
  ASSERT_GE(bytes.size(), 28u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "MIBMODEL");
  EXPECT_EQ(bytes[8], 1);   // the oldest version that holds it: no version 2 field is used
  EXPECT_EQ(bytes[12], 2);  // bfloat16
  uint64_t size = 0;
  for (int i = 0; i < 8; ++i) size |= static_cast<uint64_t>(bytes[16 + i]) << (8 * i);
  EXPECT_EQ(size, bytes.size());
  uint32_t stored = 0;
  for (int i = 0; i < 4; ++i)
    stored |= static_cast<uint32_t>(bytes[bytes.size() - 4 + i]) << (8 * i);
  EXPECT_EQ(stored, crc32(bytes.data(), bytes.size() - 4));
}

TEST_F(ModelFileTest, MissingFileIsAnError) {
  RuntimeModel model;
  std::string error;
  EXPECT_FALSE(read_model(path("absent.mib"), &model, &error));
  EXPECT_EQ(error.rfind(path("absent.mib") + ": ", 0), 0u) << error;
  EXPECT_FALSE(read_model(dir_.string(), &model, &error));
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;
}

TEST_F(ModelFileTest, WrongMagicIsAnError) {
  std::vector<uint8_t> bytes = write_bytes(small_model(), WeightPrecision::kFloat32);
  bytes[3] = 'X';
  std::string error;
  EXPECT_FALSE(parses(bytes, &error));
  EXPECT_EQ(error, "m.mib: not a model file (wrong magic)");
  const std::vector<uint8_t> text = {'h', 'e', 'l', 'l', 'o'};
  EXPECT_FALSE(parses(text, &error));
  EXPECT_EQ(error, "m.mib: not a model file (5 bytes)");
  EXPECT_FALSE(parses({}, &error));
}

TEST_F(ModelFileTest, UnsupportedVersionIsAnError) {
  std::vector<uint8_t> bytes = write_bytes(small_model(), WeightPrecision::kFloat32);
  bytes[8] = 3;
  std::string error;
  EXPECT_FALSE(parses(bytes, &error));
  EXPECT_NE(error.find("unsupported model format version 3 (this build reads 1 to 2)"),
            std::string::npos)
      << error;
  bytes[8] = 0;
  EXPECT_FALSE(parses(bytes, &error));
  bytes[8] = 1;
  bytes[12] = 9;
  EXPECT_FALSE(parses(bytes, &error));
  EXPECT_NE(error.find("unknown weight precision code 9"), std::string::npos) << error;
}

TEST_F(ModelFileTest, TruncationAtAnyByteIsAnError) {
  for (WeightPrecision precision :
       {WeightPrecision::kFloat32, WeightPrecision::kFloat16, WeightPrecision::kInt8}) {
    const std::vector<uint8_t> bytes = write_bytes(small_model(), precision);
    for (size_t size = 0; size < bytes.size(); ++size) {
      const std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(size));
      std::string error;
      ASSERT_FALSE(parses(cut, &error)) << size;
      ASSERT_EQ(error.rfind("m.mib: ", 0), 0u) << error;
      if (size >= 28) {
        EXPECT_NE(error.find("truncated"), std::string::npos) << error;
      }
    }
  }
}

TEST_F(ModelFileTest, TruncatedFileOnDiskIsAnError) {
  const std::vector<uint8_t> bytes = write_bytes(small_model(), WeightPrecision::kFloat32);
  fs::resize_file(path("model.mib"), bytes.size() - 100);
  RuntimeModel model;
  std::string error;
  EXPECT_FALSE(read_model(path("model.mib"), &model, &error));
  EXPECT_EQ(error, path("model.mib") + ": truncated: " + std::to_string(bytes.size() - 100) +
                       " bytes, the header says " + std::to_string(bytes.size()));
}

TEST_F(ModelFileTest, FlippedBytesFailTheChecksum) {
  const std::vector<uint8_t> bytes = write_bytes(small_model(), WeightPrecision::kFloat32);
  for (size_t i = 24; i < bytes.size(); ++i) {
    std::vector<uint8_t> damaged = bytes;
    damaged[i] ^= static_cast<uint8_t>(1u << (i % 8));
    std::string error;
    ASSERT_FALSE(parses(damaged, &error)) << i;
    ASSERT_EQ(error, "m.mib: checksum mismatch (the file is corrupt)") << i;
  }
  // Appended bytes contradict the stored size.
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  std::string error;
  EXPECT_FALSE(parses(longer, &error));
  EXPECT_NE(error.find("the header says"), std::string::npos) << error;
}

// With the checksum made to match, every corrupted 32-bit field (counts, sizes, codes) must be
// rejected or read without reading out of bounds or allocating what the file cannot hold.
TEST_F(ModelFileTest, CorruptFieldsWithValidChecksumNeverCrash) {
  for (WeightPrecision precision : {WeightPrecision::kFloat16, WeightPrecision::kInt8}) {
    const std::vector<uint8_t> bytes = write_bytes(small_model(), precision);
    int rejected = 0;
    for (uint32_t value : {0xFFFFFFFFu, 0x00010000u}) {
      for (size_t i = 24; i + 4 <= bytes.size() - 4; ++i) {
        std::vector<uint8_t> damaged = bytes;
        for (int k = 0; k < 4; ++k) damaged[i + k] = static_cast<uint8_t>(value >> (8 * k));
        fix_checksum(&damaged);
        std::string error;
        RuntimeModel model;
        if (!parse_model(damaged.data(), damaged.size(), "m.mib", &model, &error)) {
          ++rejected;
          ASSERT_EQ(error.rfind("m.mib: ", 0), 0u) << error;
        } else {
          ASSERT_EQ(validate_model(model), "");
        }
      }
    }
    EXPECT_GT(rejected, 0);
  }
}

TEST_F(ModelFileTest, AbsurdCountsAreRejectedBeforeAllocating) {
  std::vector<uint8_t> bytes = write_bytes(small_model(), WeightPrecision::kFloat32);
  // The joint count is the first field after the 24-byte header.
  for (int k = 0; k < 4; ++k) bytes[24 + k] = 0xFF;
  fix_checksum(&bytes);
  std::string error;
  EXPECT_FALSE(parses(bytes, &error));
  EXPECT_NE(error.find("joint count is 4294967295, more than the"), std::string::npos) << error;
}

TEST_F(ModelFileTest, InconsistentModelIsRejected) {
  std::vector<uint8_t> bytes = write_bytes(small_model(), WeightPrecision::kFloat32);
  // The last "Joint1" is the bone name (the skeleton and the profile come before the bones).
  const std::string name = "Joint1";
  const auto at = std::find_end(bytes.begin(), bytes.end(), name.begin(), name.end());
  ASSERT_NE(at, bytes.end());
  at[5] = '9';
  fix_checksum(&bytes);
  std::string error;
  EXPECT_FALSE(parses(bytes, &error));
  EXPECT_EQ(error, "m.mib: inconsistent model: bone Joint9 is not joint 1 of the skeleton");
}

TEST_F(ModelFileTest, WriteRefusesAnInconsistentModel) {
  RuntimeModel model = small_model();
  model.weights.input_std[0] = 0.0f;
  std::string error;
  EXPECT_FALSE(write_model(path("m.mib"), model, WeightPrecision::kFloat32, &error));
  EXPECT_NE(error.find("not writing an inconsistent model"), std::string::npos) << error;
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(ModelFileTest, FailedWriteLeavesNothingBehind) {
  const RuntimeModel model = small_model();
  std::string error;
  EXPECT_FALSE(write_model(path("no/such/dir/m.mib"), model, WeightPrecision::kFloat32, &error));
  EXPECT_EQ(error.rfind(path("no/such/dir/m.mib") + ": ", 0), 0u) << error;
  // The rename onto an existing folder fails after the partial file was written.
  fs::create_directories(path("taken"));
  fs::create_directories(path("taken/inside"));
  EXPECT_FALSE(write_model(path("taken"), model, WeightPrecision::kFloat32, &error));
  EXPECT_NE(error.find("cannot rename"), std::string::npos) << error;
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{"taken"});
}

TEST_F(ModelFileTest, WriteReplacesAnExistingFile) {
  std::ofstream(path("m.mib")) << "old";
  const RuntimeModel model = small_model();
  std::string error;
  ASSERT_TRUE(write_model(path("m.mib"), model, WeightPrecision::kFloat32, &error)) << error;
  RuntimeModel read;
  ASSERT_TRUE(read_model(path("m.mib"), &read, &error)) << error;
  expect_models_equal(model, read);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST(PrecisionNameTest, NamesRoundTrip) {
  for (WeightPrecision p : {WeightPrecision::kFloat32, WeightPrecision::kFloat16,
                            WeightPrecision::kBFloat16, WeightPrecision::kInt8}) {
    WeightPrecision back = WeightPrecision::kFloat32;
    ASSERT_TRUE(precision_from_name(precision_name(p), &back));
    EXPECT_EQ(back, p);
  }
  WeightPrecision unused;
  EXPECT_FALSE(precision_from_name("float64", &unused));
}

TEST(SkeletonMismatchTest, AcceptsTheModelsSkeletonAndNamesDifferences) {
  const RuntimeModel model = test::make_test_model({}, 4);
  EXPECT_EQ(skeleton_mismatch(model, model.skeleton), "");

  std::vector<Joint> joints = model.skeleton.joints();
  joints[2].offset += Vec3(1e-4, 0.0, 0.0);   // far inside the tolerance
  joints[0].offset = Vec3(100.0, 0.0, 50.0);  // the root's offset only places the character
  joints[3].end_site.reset();
  EXPECT_EQ(skeleton_mismatch(model, Skeleton(joints)), "");

  std::vector<Joint> renamed = model.skeleton.joints();
  renamed[1].name = "Spine";
  EXPECT_EQ(skeleton_mismatch(model, Skeleton(renamed)), "joint 1 is Spine, the model's is Joint1");

  std::vector<Joint> reparented = model.skeleton.joints();
  reparented[3].parent = 0;
  EXPECT_EQ(skeleton_mismatch(model, Skeleton(reparented)),
            "joint Joint3 has parent Hips, the model's has Joint1");

  std::vector<Joint> longer = model.skeleton.joints();
  longer[2].offset *= 1.5;
  EXPECT_NE(skeleton_mismatch(model, Skeleton(longer)).find("Joint2's rest offset differs"),
            std::string::npos);

  std::vector<Joint> fewer = model.skeleton.joints();
  fewer.pop_back();
  EXPECT_EQ(skeleton_mismatch(model, Skeleton(fewer)), "the skeleton has 3 joints, the model's 4");
}

}  // namespace
}  // namespace mib
