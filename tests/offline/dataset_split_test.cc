// Dataset splits by file name, and finding clips under folders.
#include "mib/offline/dataset_split.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "offline/dataset_test_support.h"

namespace mib {
namespace {

TEST(DatasetSplit, BandaiNamcoTestTakesEndInZero) {
  EXPECT_TRUE(is_test_clip("a/dataset-2_walk_normal_010.bvh"));
  EXPECT_TRUE(is_test_clip("dataset-1_dance-long_normal_100.bvh"));
  EXPECT_FALSE(is_test_clip("dataset-2_raise-up-both-hands_active_001.bvh"));
  EXPECT_FALSE(is_test_clip("dataset-2_walk_normal_019.bvh"));
  // Not Bandai Namco names: training.
  EXPECT_FALSE(is_test_clip("dataset-2_010.bvh"));
  EXPECT_FALSE(is_test_clip("dataset-x_walk_normal_010.bvh"));
  EXPECT_FALSE(is_test_clip("dataset-2_walk_normal_10.bvh"));
}

TEST(DatasetSplit, LafanHoldsOutSubjectFour) {
  EXPECT_TRUE(is_test_clip("/x/lafan1/full/fallAndGetUp1_subject4.bvh"));
  EXPECT_TRUE(is_test_clip("aiming2_subject4_turn.bvh"));
  EXPECT_FALSE(is_test_clip("walk4_subject1.bvh"));
  EXPECT_FALSE(is_test_clip("aiming1_subject1_walk2.bvh"));
  EXPECT_FALSE(is_test_clip("walk1_subject14.bvh"));
  EXPECT_FALSE(is_test_clip("walk_subject4.bvh"));  // no take number
  EXPECT_FALSE(is_test_clip("walk1_subject4x.bvh"));
}

TEST(DatasetSplit, DogTestTakesAreListed) {
  EXPECT_TRUE(is_test_clip("mann-dog/D1_047z_KAN01_005.bvh"));
  EXPECT_TRUE(is_test_clip("D1_ex04_KAN02_004.bvh"));
  EXPECT_FALSE(is_test_clip("D1_006_KAN01_001.bvh"));
  EXPECT_FALSE(is_test_clip("some_clip.bvh"));  // unknown names train
}

TEST(DatasetSplit, ParsesSplitNames) {
  DatasetSplit split = DatasetSplit::kAll;
  EXPECT_TRUE(parse_dataset_split("test", &split));
  EXPECT_EQ(split, DatasetSplit::kTest);
  EXPECT_STREQ(dataset_split_name(split), "test");
  EXPECT_TRUE(parse_dataset_split("train", &split));
  EXPECT_EQ(split, DatasetSplit::kTrain);
  EXPECT_FALSE(parse_dataset_split("validation", &split));
}

TEST(DatasetSplit, FindsBvhFilesRecursivelySortedAndSelectsSplits) {
  test::ScratchDir dir;
  std::filesystem::create_directories(dir.path() / "b/deeper");
  for (const char* name : {"b/deeper/walk1_subject4.bvh", "b/walk1_subject1.BVH", "a.bvh",
                           "b/notes.txt", "b/dataset-2_walk_normal_020.bvh"}) {
    write_file_atomically(dir.file(name), "");
  }
  const std::vector<std::string> files =
      find_motion_files({dir.file("b"), dir.file("a.bvh"), dir.file("b/walk1_subject1.BVH")});
  EXPECT_EQ(files, (std::vector<std::string>{dir.file("b/dataset-2_walk_normal_020.bvh"),
                                             dir.file("b/deeper/walk1_subject4.bvh"),
                                             dir.file("b/walk1_subject1.BVH"), dir.file("a.bvh")}));
  EXPECT_EQ(select_split(files, DatasetSplit::kTest),
            (std::vector<std::string>{dir.file("b/dataset-2_walk_normal_020.bvh"),
                                      dir.file("b/deeper/walk1_subject4.bvh")}));
  EXPECT_EQ(select_split(files, DatasetSplit::kTrain),
            (std::vector<std::string>{dir.file("b/walk1_subject1.BVH"), dir.file("a.bvh")}));
  EXPECT_EQ(select_split(files, DatasetSplit::kAll), files);
  try {
    find_motion_files({dir.file("missing")});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir.file("missing") + ": no such file or folder");
  }
}

}  // namespace
}  // namespace mib
