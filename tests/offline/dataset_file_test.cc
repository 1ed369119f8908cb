// The dataset file: CRC-32, a write/read round trip with statistics, and the errors for corrupt,
// truncated, foreign and future files.
#include "mib/offline/dataset_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "mib/core/crc32.h"
#include "mib/offline/error.h"
#include "offline/dataset_test_support.h"

namespace mib {
namespace {

TEST(Crc32, MatchesTheStandardCheckValueAndIsIncremental) {
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(crc32("", 0), 0u);
  std::string data(1000, '\0');
  std::mt19937 rng(1);
  for (char& c : data) c = static_cast<char>(rng());
  const uint32_t whole = crc32(data.data(), data.size());
  for (const size_t split : {1u, 7u, 8u, 9u, 500u, 999u}) {
    Crc32 crc;
    crc.update(data.data(), split);
    crc.update(data.data() + split, data.size() - split);
    EXPECT_EQ(crc.value(), whole) << split;
  }
}

FeatureLayout small_layout() {
  FeatureDims d;
  d.joints = 1;
  d.contacts = 1;
  d.phase_channels = 1;
  return FeatureLayout(d);
}

DatasetHeader small_header(const FeatureLayout& layout, long long samples) {
  DatasetHeader h;
  h.input_labels = input_labels(layout, {});
  h.output_labels = output_labels(layout, {});
  h.bones = {"Hips"};
  h.bone_joints = {0};
  h.contacts = {"LeftFoot"};
  h.style_labels = {"walk-style"};
  h.content_labels = {"walk", "run"};
  h.profile = "test";
  h.frame_rate = 60.0;
  h.build.split = "train";
  h.build.offset_min = 1.5;
  h.build.offset_max = 30.0;
  h.build.offset_policy = "shrink-to-clip";
  h.build.seed = 1234567890123ull;
  h.build.phases = "none";
  h.sources = {"a.bvh", "b.bvh"};
  DatasetSequence first;
  first.source = 0;
  first.samples = samples / 2;
  first.frames = static_cast<int>(samples / 2 + 1);
  first.content = 1;
  first.style = 0;
  DatasetSequence empty;
  empty.source = 1;
  empty.first_sample = samples / 2;
  DatasetSequence second = first;
  second.source = 1;
  second.mirrored = true;
  second.first_sample = samples / 2;
  second.samples = samples - samples / 2;
  second.content = -1;
  second.style = -1;
  h.sequences = {first, empty, second};
  return h;
}

// Rows whose values are known: dimension i of row r is r * (i + 1) % 7 - 3, except dimension 2,
// which is constant (its std becomes 1).
std::vector<float> row_values(int row, int size) {
  std::vector<float> v(size);
  for (int i = 0; i < size; ++i) v[i] = static_cast<float>((row * (i + 1)) % 7 - 3) * 0.5f;
  v[2] = 4.25f;
  return v;
}

std::string write_small_dataset(const test::ScratchDir& dir, int samples) {
  const FeatureLayout layout = small_layout();
  const std::string path = dir.file("small.mibdata");
  DatasetWriter writer(path, layout);
  for (int r = 0; r < samples; ++r) {
    const std::vector<float> x = row_values(r, layout.input_size());
    const std::vector<float> y = row_values(r + 1000, layout.output_size());
    writer.append(x.data(), y.data());
  }
  writer.finish(small_header(layout, samples));
  return path;
}

TEST(DatasetFile, RoundTripsRowsHeaderAndStatistics) {
  test::ScratchDir dir;
  const int samples = 37;
  const std::string path = write_small_dataset(dir, samples);
  const DatasetReader reader(path);
  const FeatureLayout layout = small_layout();
  ASSERT_EQ(reader.samples(), samples);
  ASSERT_EQ(reader.input_size(), layout.input_size());
  ASSERT_EQ(reader.output_size(), layout.output_size());
  EXPECT_EQ(reader.layout(), layout);
  EXPECT_EQ(std::filesystem::file_size(path),
            static_cast<uintmax_t>(kDatasetPreambleSize + kDatasetTrailerSize) +
                static_cast<uintmax_t>(samples) * 4 * (layout.input_size() + layout.output_size()) +
                reader.header_json().size());
  for (int r = 0; r < samples; ++r) {
    const std::vector<float> x = row_values(r, layout.input_size());
    const std::vector<float> y = row_values(r + 1000, layout.output_size());
    EXPECT_EQ(std::memcmp(reader.input_row(r), x.data(), 4 * x.size()), 0) << r;
    EXPECT_EQ(std::memcmp(reader.output_row(r), y.data(), 4 * y.size()), 0) << r;
  }
  EXPECT_EQ(reader.input(5)[3], row_values(5, layout.input_size())[3]);

  const DatasetHeader& h = reader.header();
  EXPECT_EQ(h.dims, layout.dims());
  EXPECT_EQ(h.input_labels, input_labels(layout, {}));
  EXPECT_EQ(h.profile, "test");
  EXPECT_EQ(h.frame_rate, 60.0);
  EXPECT_EQ(h.build.offset_min, 1.5);
  EXPECT_EQ(h.build.seed, 1234567890123ull);
  EXPECT_EQ(h.build.offset_policy, "shrink-to-clip");
  EXPECT_EQ(h.sources, (std::vector<std::string>{"a.bvh", "b.bvh"}));
  EXPECT_EQ(h.content_labels, (std::vector<std::string>{"walk", "run"}));
  ASSERT_EQ(h.sequences.size(), 3u);
  EXPECT_TRUE(h.sequences[2].mirrored);
  EXPECT_EQ(h.sequences[0].content, 1);
  EXPECT_EQ(h.sequences[2].style, -1);
  EXPECT_EQ(reader.sequence_of(0), 0);
  EXPECT_EQ(reader.sequence_of(samples / 2 - 1), 0);
  EXPECT_EQ(reader.sequence_of(samples / 2), 2);  // the empty sequence holds no sample
  EXPECT_EQ(reader.sequence_of(samples - 1), 2);
  const std::vector<int> ids = reader.sequence_ids();
  ASSERT_EQ(ids.size(), static_cast<size_t>(samples));
  for (int r = 0; r < samples; ++r) EXPECT_EQ(ids[r], reader.sequence_of(r));

  // Population statistics, recomputed in two passes.
  for (int i = 0; i < layout.input_size(); ++i) {
    double sum = 0.0;
    for (int r = 0; r < samples; ++r) sum += row_values(r, layout.input_size())[i];
    const double mean = sum / samples;
    double squares = 0.0;
    for (int r = 0; r < samples; ++r) {
      const double d = row_values(r, layout.input_size())[i] - mean;
      squares += d * d;
    }
    const double std = std::sqrt(squares / samples);
    EXPECT_NEAR(h.input_mean[i], mean, 1e-6) << i;
    EXPECT_NEAR(h.input_std[i], std < 1e-6 ? 1.0 : std, 1e-6) << i;
  }
  EXPECT_EQ(h.input_std[2], 1.0f);  // the constant dimension
  EXPECT_EQ(h.input_mean[2], 4.25f);
}

TEST(DatasetFile, ChecksumCatchesAFlippedByte) {
  test::ScratchDir dir;
  const std::string path = write_small_dataset(dir, 10);
  std::string bytes = test::file_bytes(path);
  bytes[kDatasetPreambleSize + 17] ^= 0x10;
  test::write_bytes(path, bytes);
  try {
    DatasetReader reader(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": checksum mismatch"), std::string::npos)
        << e.what();
  }
  // The trainer may skip the check on files it has verified before.
  EXPECT_NO_THROW(DatasetReader(path, false));
}

TEST(DatasetFile, TruncatedFilesAreReportedByName) {
  test::ScratchDir dir;
  const std::string path = write_small_dataset(dir, 10);
  const std::string bytes = test::file_bytes(path);
  for (const size_t keep : {bytes.size() - 1, bytes.size() / 2, size_t{70}, size_t{3}, size_t{0}}) {
    const std::string cut = dir.file("cut.mibdata");
    test::write_bytes(cut, bytes.substr(0, keep));
    try {
      DatasetReader reader(cut);
      FAIL() << "no error for " << keep << " bytes";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(cut + ": truncated", 0), 0u) << message;
    }
  }
}

TEST(DatasetFile, ForeignAndFutureFilesAreRejected) {
  test::ScratchDir dir;
  const std::string path = write_small_dataset(dir, 4);
  std::string bytes = test::file_bytes(path);
  std::string foreign = bytes;
  foreign[0] = 'X';
  test::write_bytes(path, foreign);
  EXPECT_THROW(
      {
        try {
          DatasetReader reader(path);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("not a mib dataset file"), std::string::npos);
          throw;
        }
      },
      Error);
  std::string future = bytes;
  future[8] = 2;
  test::write_bytes(path, future);
  try {
    DatasetReader reader(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unsupported dataset format version 2"), std::string::npos)
        << e.what();
  }
  try {
    DatasetReader reader(dir.file("missing.mibdata"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.mibdata"), std::string::npos);
  }
}

TEST(DatasetFile, UnfinishedWriterLeavesNothingBehind) {
  test::ScratchDir dir;
  const std::string path = dir.file("unfinished.mibdata");
  {
    DatasetWriter writer(path, small_layout());
    const std::vector<float> x(small_layout().input_size(), 1.0f);
    const std::vector<float> y(small_layout().output_size(), 2.0f);
    writer.append(x.data(), y.data());
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(DatasetFile, EmptyDatasetHasUnitStd) {
  test::ScratchDir dir;
  const FeatureLayout layout = small_layout();
  const std::string path = dir.file("empty.mibdata");
  DatasetWriter writer(path, layout);
  DatasetHeader header = small_header(layout, 0);
  header.sequences.clear();
  writer.finish(header);
  const DatasetReader reader(path);
  EXPECT_EQ(reader.samples(), 0);
  EXPECT_EQ(reader.header().input_std, std::vector<float>(layout.input_size(), 1.0f));
  EXPECT_EQ(reader.header().output_mean, std::vector<float>(layout.output_size(), 0.0f));
}

}  // namespace
}  // namespace mib
