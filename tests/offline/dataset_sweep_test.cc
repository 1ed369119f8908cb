// Sweeps every BVH file of the data root: the frame count that `mib inspect` reports (the reader's)
// equals the file's own "Frames:" line, and the profile derived from each clip equals its dataset's
// shipped profile, so derivation is consistent across a whole dataset and not just one clip.
// Reads the files in-process (a few seconds for ~2,900 files) rather than spawning mib per file.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/profile_io.h"
#include "test_support.h"

namespace mib {
namespace {

std::vector<std::string> data_root_bvh_files() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(test::data_root())) {
    if (entry.is_regular_file() && entry.path().extension() == ".bvh") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The number after "Frames:" in the MOTION section, or -1.
long long header_frame_count(const std::string& text) {
  const size_t motion = text.find("MOTION");
  const size_t at = text.find("Frames:", motion == std::string::npos ? 0 : motion);
  if (at == std::string::npos) return -1;
  return std::stoll(text.substr(at + 7, 32));
}

// The shipped profile for a file of the data root, by its dataset folder.
std::string profile_for(const std::string& file) {
  const std::string relative = file.substr(test::data_root().size());
  for (const char* dataset : {"bandai-namco", "lafan1", "mann-dog"}) {
    if (relative.find(std::string("/") + dataset + "/") == 0) {
      return std::string(MIB_SOURCE_DIR) + "/profiles/" + dataset + ".json";
    }
  }
  return {};
}

TEST(DatasetSweep, FrameCountEqualsTheFramesLine) {
  MIB_REQUIRE_DATA("");
  const std::vector<std::string> files = data_root_bvh_files();
  ASSERT_FALSE(files.empty());
  int mismatches = 0;
  for (const std::string& file : files) {
    const std::string text = read_file(file);
    const long long expected = header_frame_count(text);
    try {
      const Clip clip = parse_bvh(text, file);
      if (clip.num_frames() != expected && ++mismatches <= 10) {
        ADD_FAILURE() << file << ": read " << clip.num_frames() << " frames, Frames: says "
                      << expected;
      }
    } catch (const Error& e) {
      if (++mismatches <= 10) ADD_FAILURE() << e.what();
    }
  }
  EXPECT_EQ(mismatches, 0) << "of " << files.size() << " files";
}

TEST(DatasetSweep, DerivedProfileEqualsTheShippedOne) {
  MIB_REQUIRE_DATA("");
  int checked = 0;
  int mismatches = 0;
  for (const std::string& file : data_root_bvh_files()) {
    const std::string profile_path = profile_for(file);
    if (profile_path.empty()) continue;
    const SkeletonProfile shipped = read_profile(profile_path);
    try {
      SkeletonProfile derived = derive_profile(read_bvh(file));
      derived.name = shipped.name;
      ++checked;
      if (format_profile(derived) != format_profile(shipped) && ++mismatches <= 10) {
        ADD_FAILURE() << file << " derives\n" << format_profile(derived) << "not " << profile_path;
      }
    } catch (const Error& e) {
      if (++mismatches <= 10) ADD_FAILURE() << e.what();
    }
  }
  EXPECT_GT(checked, 0);
  EXPECT_EQ(mismatches, 0) << "of " << checked << " files";
}

}  // namespace
}  // namespace mib
