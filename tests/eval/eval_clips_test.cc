// Input expansion, motion classes from file names, and parallel reading.
#include "mib/eval/eval_clips.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "mib/offline/error.h"
#include "test_support.h"

namespace mib::eval {
namespace {

TEST(MotionClass, BandaiNamcoContent) {
  EXPECT_EQ(motion_class_from_path("a/dataset-2_walk-turn-left_active_010.bvh"), "walk-turn-left");
  EXPECT_EQ(motion_class_from_path("dataset-1_bow_chimpira_001.bvh"), "bow");
}

TEST(MotionClass, Lafan1Theme) {
  EXPECT_EQ(motion_class_from_path("/x/lafan1/full/fallAndGetUp1_subject4.bvh"), "fallAndGetUp");
  EXPECT_EQ(motion_class_from_path("obstacles3_subject4.bvh"), "obstacles");
}

TEST(MotionClass, OtherNamesHaveNone) {
  EXPECT_EQ(motion_class_from_path("D1_006_KAN01_002.bvh"), "");
  EXPECT_EQ(motion_class_from_path("walker.bvh"), "");
}

TEST(ExpandInputs, FoldersFilesAndErrors) {
  const std::string folder = mib::test::fixture_path("eval");
  const std::vector<std::string> all = expand_motion_inputs({folder});
  ASSERT_EQ(all.size(), 3u);  // slide, spin, walker; sorted
  EXPECT_EQ(std::filesystem::path(all[0]).filename(), "slide.bvh");
  EXPECT_EQ(std::filesystem::path(all[2]).filename(), "walker.bvh");
  // A file named again (directly) is kept once.
  EXPECT_EQ(expand_motion_inputs({folder, all[1]}).size(), 3u);
  EXPECT_THROW(expand_motion_inputs({folder + "/missing.bvh"}), Error);
  const std::filesystem::path empty = std::filesystem::temp_directory_path() / "mib_eval_empty";
  std::filesystem::create_directories(empty);
  EXPECT_THROW(expand_motion_inputs({empty.string()}), Error);
}

TEST(ReadEvalClips, ReadsInOrderOnThreads) {
  const std::vector<std::string> paths = expand_motion_inputs({mib::test::fixture_path("eval")});
  int calls = 0;
  const std::vector<EvalClip> clips = read_eval_clips(paths, 2, [&](int done, int total) {
    ++calls;
    EXPECT_LE(done, total);
  });
  ASSERT_EQ(clips.size(), 3u);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(clips[0].path, paths[0]);
  EXPECT_EQ(clips[2].clip.num_frames(), 160);
  EXPECT_THROW(read_eval_clips({paths[0], mib::test::fixture_path("eval/README.md")}, 2), Error);
}

}  // namespace
}  // namespace mib::eval
