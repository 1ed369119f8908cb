// The project's train/test splits (dataset_split.h) on the real file names of each dataset family,
// as `mib contact-phases --split` and the other dataset commands apply them.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "mib/offline/dataset_split.h"
#include "test_support.h"

namespace mib {
namespace {

std::string stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

TEST(DatasetSplitNames, EachFamilysRuleOnNamedFiles) {
  // Bandai Namco: the 3-digit take ends in 0.
  EXPECT_TRUE(is_test_clip("x/dataset-1_walk_normal_010.bvh"));
  EXPECT_TRUE(is_test_clip("dataset-2_wave-left-hand_tired_100.bvh"));
  EXPECT_FALSE(is_test_clip("x/dataset-1_walk_normal_001.bvh"));
  EXPECT_FALSE(is_test_clip("dataset-2_walk-turn-left_elderly_011.bvh"));
  // LaFAN1: subject 4, whole takes and segments.
  EXPECT_TRUE(is_test_clip("lafan1/full/obstacles3_subject4.bvh"));
  EXPECT_TRUE(is_test_clip("lafan1/segments/fight1_subject4_walk2.bvh"));
  EXPECT_FALSE(is_test_clip("lafan1/full/walk4_subject1.bvh"));
  EXPECT_FALSE(is_test_clip("lafan1/segments/aiming1_subject1_walk.bvh"));
  // MANN dog: the five listed takes.
  EXPECT_TRUE(is_test_clip("mann-dog/D1_006_KAN01_002.bvh"));
  EXPECT_TRUE(is_test_clip("D1_ex04_KAN02_004.BVH"));
  EXPECT_FALSE(is_test_clip("mann-dog/D1_006_KAN01_001.bvh"));
  // Unknown names have no held-out part.
  EXPECT_FALSE(is_test_clip("clip.bvh"));
}

TEST(DatasetSplitNames, RealBandaiNamcoFolders) {
  MIB_REQUIRE_DATA("bandai-namco");
  const std::vector<std::string> all = find_motion_files({test::data_path("bandai-namco")});
  const std::vector<std::string> test_files = select_split(all, DatasetSplit::kTest);
  const std::vector<std::string> train_files = select_split(all, DatasetSplit::kTrain);
  ASSERT_GT(all.size(), 2000u);
  EXPECT_EQ(test_files.size() + train_files.size(), all.size());
  for (const std::string& file : test_files) EXPECT_EQ(stem(file).back(), '0') << file;
  for (const std::string& file : train_files) EXPECT_NE(stem(file).back(), '0') << file;
  // Roughly one take in ten (take ids end in 0..9, 5 withheld).
  EXPECT_GT(test_files.size(), all.size() / 15);
  EXPECT_LT(test_files.size(), all.size() / 5);
  // Sorted and deterministic.
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end()));
  EXPECT_EQ(find_motion_files({test::data_path("bandai-namco")}), all);
}

TEST(DatasetSplitNames, RealLafan1AndDogFolders) {
  MIB_REQUIRE_DATA("lafan1");
  MIB_REQUIRE_DATA("mann-dog");
  const std::vector<std::string> lafan = find_motion_files({test::data_path("lafan1")});
  const std::vector<std::string> lafan_test = select_split(lafan, DatasetSplit::kTest);
  ASSERT_FALSE(lafan_test.empty());
  for (const std::string& file : lafan) {
    EXPECT_EQ(is_test_clip(file), stem(file).find("_subject4") != std::string::npos) << file;
  }
  const std::vector<std::string> dog =
      select_split(find_motion_files({test::data_path("mann-dog")}), DatasetSplit::kTest);
  std::vector<std::string> dog_stems;
  for (const std::string& file : dog) dog_stems.push_back(stem(file));
  EXPECT_EQ(dog_stems,
            (std::vector<std::string>{"D1_006_KAN01_002", "D1_010_KAN01_004", "D1_047z_KAN01_005",
                                      "D1_053_KAN01_002", "D1_ex04_KAN02_004"}));
}

}  // namespace
}  // namespace mib
