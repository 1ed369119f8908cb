// Read -> write -> read over every BVH file of the data root: the frame count matches the file's
// "Frames:" line, the second read has the same skeleton and channel layout, and every joint's
// global position (end sites included) agrees to 1e-4 on every frame.
//
// The files are split into shards, each its own test, so that `ctest -j` spreads them over the
// cores (the suite also runs under the sanitizers, where this is the slowest test).
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "test_support.h"

namespace mib {
namespace {

constexpr int kShards = 8;
constexpr double kTolerance = 1e-4;

// Every .bvh under the data root, sorted so that shards are stable.
const std::vector<std::string>& all_bvh_files() {
  static const std::vector<std::string> files = [] {
    std::vector<std::string> result;
    std::error_code ec;
    for (auto it = std::filesystem::recursive_directory_iterator(test::data_root(), ec);
         !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
      if (it->is_regular_file() && it->path().extension() == ".bvh") {
        result.push_back(it->path().string());
      }
    }
    std::sort(result.begin(), result.end());
    return result;
  }();
  return files;
}

// The number after "Frames:", found independently of the reader.
long long declared_frames(std::string_view text) {
  const std::size_t at = text.find("Frames:");
  if (at == std::string_view::npos) return -1;
  std::size_t pos = at + 7;
  while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t')) ++pos;
  long long value = -1;
  std::from_chars(text.data() + pos, text.data() + text.size(), value);
  return value;
}

// Largest distance between corresponding joint and end-site positions over all frames.
double max_position_error(const Clip& a, const Clip& b) {
  GlobalPose ga;
  GlobalPose gb;
  double worst = 0.0;
  for (int f = 0; f < a.num_frames(); ++f) {
    forward_kinematics(a.skeleton, a.frames[f], &ga);
    forward_kinematics(b.skeleton, b.frames[f], &gb);
    for (int j = 0; j < a.skeleton.num_joints(); ++j) {
      worst = std::max(worst, (ga.positions[j] - gb.positions[j]).norm());
      if (a.skeleton.joint(j).end_site) {
        worst = std::max(
            worst,
            (end_site_position(a.skeleton, ga, j) - end_site_position(b.skeleton, gb, j)).norm());
      }
    }
  }
  return worst;
}

void check_round_trip(const std::string& path, double* worst) {
  SCOPED_TRACE(path);
  const std::string text = read_file(path);
  const Clip clip = parse_bvh(text, path);
  ASSERT_EQ(clip.num_frames(), declared_frames(text));
  ASSERT_EQ(clip.validate(), "");
  const std::string written = format_bvh(clip);
  const Clip again = parse_bvh(written, path + " (written)");
  ASSERT_TRUE(skeletons_equal(clip.skeleton, again.skeleton, 0.0));
  for (int j = 0; j < clip.skeleton.num_joints(); ++j) {
    // Every real file has three rotation axes per joint, so its layout must survive as is.
    ASSERT_EQ(clip.skeleton.joint(j).channels, again.skeleton.joint(j).channels) << "joint " << j;
  }
  ASSERT_EQ(again.num_frames(), clip.num_frames());
  ASSERT_EQ(again.frame_time, clip.frame_time);
  const double error = max_position_error(clip, again);
  EXPECT_LT(error, kTolerance);
  *worst = std::max(*worst, error);
}

class BvhRoundTrip : public testing::TestWithParam<int> {};

TEST_P(BvhRoundTrip, EveryDataFile) {
  MIB_REQUIRE_DATA("");
  const std::vector<std::string>& files = all_bvh_files();
  if (files.empty()) GTEST_SKIP() << "no .bvh files under " << test::data_root();
  const int shard = GetParam();
  double worst = 0.0;
  int checked = 0;
  for (std::size_t i = static_cast<std::size_t>(shard); i < files.size(); i += kShards) {
    try {
      check_round_trip(files[i], &worst);
    } catch (const Error& e) {
      ADD_FAILURE() << e.what();
    }
    ++checked;
    if (HasFatalFailure()) return;
  }
  RecordProperty("files", checked);
  std::printf("shard %d: %d files, largest global position difference %.3g\n", shard, checked,
              worst);
}

INSTANTIATE_TEST_SUITE_P(Shards, BvhRoundTrip, testing::Range(0, kShards));

}  // namespace
}  // namespace mib
