// BVH writer: exact text for a small clip, channel layouts kept or replaced, motion that the layout
// cannot carry, rejections, and the atomic write.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "test_support.h"

namespace mib {
namespace {

using test::fixture_path;

Joint make_joint(const std::string& name, int parent, const Vec3& offset) {
  Joint joint;
  joint.name = name;
  joint.parent = parent;
  joint.offset = offset;
  return joint;
}

// Root "R" and a child "C" with an end site, no channel layout, one frame.
Clip two_joint_clip() {
  std::vector<Joint> joints = {make_joint("R", -1, Vec3(0, 1, 0)),
                               make_joint("C", 0, Vec3(0, 2.5, 0))};
  joints[1].end_site = Vec3(0, 1, 0);
  Clip clip;
  clip.skeleton = Skeleton(joints);
  clip.frame_time = 0.0333333;
  Pose pose = rest_pose(clip.skeleton);
  pose.translations[0] = Vec3(1, 2, 3);
  pose.rotations[1] = quat_from_axis_angle(2, degrees_to_radians(90));
  clip.frames.push_back(pose);
  return clip;
}

// Global joint positions of every frame agree to `tolerance`, joints matched by name.
void expect_same_motion(const Clip& a, const Clip& b, double tolerance) {
  ASSERT_EQ(a.num_frames(), b.num_frames());
  ASSERT_EQ(a.skeleton.num_joints(), b.skeleton.num_joints());
  for (int f = 0; f < a.num_frames(); ++f) {
    const GlobalPose ga = forward_kinematics(a.skeleton, a.frames[f]);
    const GlobalPose gb = forward_kinematics(b.skeleton, b.frames[f]);
    for (int j = 0; j < a.skeleton.num_joints(); ++j) {
      const int k = b.skeleton.find(a.skeleton.joint(j).name);
      ASSERT_GE(k, 0);
      EXPECT_LT((ga.positions[j] - gb.positions[k]).norm(), tolerance)
          << "frame " << f << ", joint " << a.skeleton.joint(j).name;
      EXPECT_LT(quat_angle_between(ga.rotations[j], gb.rotations[k]), 1e-9);
    }
  }
}

TEST(BvhWriter, FormatsDefaultLayoutExactly) {
  const std::string expected =
      "HIERARCHY\n"
      "ROOT R\n"
      "{\n"
      "\tOFFSET 0 1 0\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "\tJOINT C\n"
      "\t{\n"
      "\t\tOFFSET 0 2.5 0\n"
      "\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n"
      "\t\tEnd Site\n"
      "\t\t{\n"
      "\t\t\tOFFSET 0 1 0\n"
      "\t\t}\n"
      "\t}\n"
      "}\n"
      "MOTION\n"
      "Frames: 1\n"
      "Frame Time: 0.0333333\n"
      "1 2 3 0 0 0 90 0 0\n";
  EXPECT_EQ(format_bvh(two_joint_clip()), expected);
}

TEST(BvhWriter, KeepsThreeAxisLayoutsAndOrders) {
  const Clip clip = read_bvh(fixture_path("bvh/crlf_tabs_zxy.bvh"));
  const std::string text = format_bvh(clip);
  EXPECT_NE(text.find("\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"),
            std::string::npos);
  EXPECT_NE(text.find("\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"), std::string::npos);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  const Clip again = parse_bvh(text, "written");
  EXPECT_TRUE(skeletons_equal(clip.skeleton, again.skeleton, 0.0));
  EXPECT_EQ(again.skeleton.joint(0).channels, clip.skeleton.joint(0).channels);
  EXPECT_EQ(again.frame_time, clip.frame_time);
  expect_same_motion(clip, again, 1e-9);
}

TEST(BvhWriter, ReplacesLayoutsThatCannotCarryARotation) {
  const Clip clip = read_bvh(fixture_path("bvh/channels.bvh"));
  const std::string text = format_bvh(clip);
  const char* expected_lines[] = {
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n",  // Root
      "\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n",                              // Fixed
      "\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n",                            // Twist
      "\t\t\t\tCHANNELS 4 Zposition Zrotation Yrotation Xrotation\n",                // Slider
      "\t\t\t\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n",  // Odd
  };
  for (const char* line : expected_lines) EXPECT_NE(text.find(line), std::string::npos) << line;
  const Clip again = parse_bvh(text, "written");
  EXPECT_TRUE(skeletons_equal(clip.skeleton, again.skeleton, 0.0));
  expect_same_motion(clip, again, 1e-9);
}

TEST(BvhWriter, AddsPositionChannelsWhenTranslationsMove) {
  Clip clip = two_joint_clip();
  clip.frames[0].translations[1] = Vec3(0, 3, 0.5);  // C has no position channel by default
  const std::string text = format_bvh(clip);
  EXPECT_NE(
      text.find("\t\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"),
      std::string::npos);
  const Clip again = parse_bvh(text, "written");
  EXPECT_LT((again.frames[0].translations[1] - Vec3(0, 3, 0.5)).norm(), 1e-12);
  expect_same_motion(clip, again, 1e-9);
}

TEST(BvhWriter, WritesDepthFirstWhateverTheJointOrder) {
  // Parents first but breadth-first: R, A, B, A1. The file lists R, A, A1, B.
  const std::vector<Joint> joints = {
      make_joint("R", -1, Vec3(0, 0, 0)), make_joint("A", 0, Vec3(1, 0, 0)),
      make_joint("B", 0, Vec3(-1, 0, 0)), make_joint("A1", 1, Vec3(0, 1, 0))};
  Clip clip;
  clip.skeleton = Skeleton(joints);
  Pose pose = rest_pose(clip.skeleton);
  pose.rotations[1] = quat_from_axis_angle(0, 0.3);
  pose.rotations[2] = quat_from_axis_angle(1, -0.7);
  pose.rotations[3] = quat_from_axis_angle(2, 1.1);
  clip.frames = {pose, rest_pose(clip.skeleton)};
  const Clip again = parse_bvh(format_bvh(clip), "written");
  ASSERT_EQ(again.skeleton.num_joints(), 4);
  EXPECT_EQ(again.skeleton.joint(2).name, "A1");
  EXPECT_EQ(again.skeleton.joint(3).name, "B");
  expect_same_motion(clip, again, 1e-9);
}

TEST(BvhWriter, WritesFrameTimeAndPositionsWithFullPrecision) {
  Clip clip = two_joint_clip();
  clip.frame_time = 1.0 / 120.0;
  clip.frames[0].translations[0] = Vec3(1.0 / 3.0, 1e-7, -123456.789012345);
  const Clip again = parse_bvh(format_bvh(clip), "written");
  EXPECT_EQ(again.frame_time, clip.frame_time);
  EXPECT_EQ(again.frames[0].translations[0], clip.frames[0].translations[0]);
}

TEST(BvhWriter, WritesAClipWithoutFrames) {
  Clip clip = two_joint_clip();
  clip.frames.clear();
  const Clip again = parse_bvh(format_bvh(clip), "written");
  EXPECT_EQ(again.num_frames(), 0);
  EXPECT_TRUE(skeletons_equal(clip.skeleton, again.skeleton, 0.0));
}

std::string format_error(const Clip& clip) {
  try {
    format_bvh(clip);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BvhWriter, RejectsClipsItCannotWrite) {
  Clip clip = two_joint_clip();
  clip.frames[0].translations[0].x() = std::nan("");
  EXPECT_EQ(format_error(clip),
            "cannot write BVH: frame 0, joint \"R\": the rotation or translation is not finite");

  clip = two_joint_clip();
  clip.frames[0].rotations[1] = Quat(0, 0, 0, 0);
  EXPECT_EQ(format_error(clip),
            "cannot write BVH: frame 0, joint \"C\": the rotation or translation is not finite");

  clip = two_joint_clip();
  clip.frames[0].rotations.pop_back();
  EXPECT_EQ(format_error(clip),
            "cannot write BVH: frame 0 does not have one rotation and translation per joint");

  clip = two_joint_clip();
  clip.frame_time = 0.0;
  EXPECT_EQ(format_error(clip), "cannot write BVH: the frame time must be positive and finite");

  clip = two_joint_clip();
  clip.skeleton.mutable_joint(1).name = "R";
  EXPECT_EQ(format_error(clip), "cannot write BVH: joint 1 (\"R\"): duplicate name");

  clip = two_joint_clip();
  clip.skeleton.mutable_joint(1).name = "C ";
  EXPECT_EQ(format_error(clip),
            "cannot write BVH: joint name \"C \" starts or ends with whitespace");
  clip.skeleton.mutable_joint(1).name = "C{";
  EXPECT_EQ(format_error(clip), "cannot write BVH: joint name \"C{\" contains a brace");
  clip.skeleton.mutable_joint(1).name = "C\nD";
  EXPECT_EQ(format_error(clip),
            "cannot write BVH: joint name \"C\nD\" contains a control character");
  // Inner spaces are fine: the reader takes the rest of the line as the name.
  clip.skeleton.mutable_joint(1).name = "Left Hand";
  EXPECT_EQ(parse_bvh(format_bvh(clip), "written").skeleton.joint(1).name, "Left Hand");
}

class BvhWriterFile : public test::ScratchDirTest {};

TEST_F(BvhWriterFile, WritesAndOverwrites) {
  const std::string path = (dir_ / "out.bvh").string();
  write_file_atomically(path, "old content that is longer than the new one");
  const Clip clip = two_joint_clip();
  write_bvh(clip, path);
  EXPECT_EQ(read_file(path), format_bvh(clip));
  EXPECT_EQ(read_bvh(path).num_frames(), 1);
  EXPECT_EQ(entries(), 1);  // no temporary file left behind
}

TEST_F(BvhWriterFile, FailsWithoutLeavingFiles) {
  // The target is a non-empty folder: the temporary file is written, the rename fails.
  std::filesystem::create_directories(dir_ / "taken" / "inside");
  const std::string path = (dir_ / "taken").string();
  EXPECT_THROW(write_bvh(two_joint_clip(), path), Error);
  EXPECT_EQ(entries(), 1);
  EXPECT_TRUE(std::filesystem::is_directory(path));

  const std::string missing = (dir_ / "no" / "such" / "dir.bvh").string();
  try {
    write_bvh(two_joint_clip(), missing);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write " + missing + ": No such file or directory");
  }
  // An unwritable clip fails before any file is touched.
  Clip bad = two_joint_clip();
  bad.frame_time = -1;
  EXPECT_THROW(write_bvh(bad, (dir_ / "bad.bvh").string()), Error);
  EXPECT_EQ(entries(), 1);
}

}  // namespace
}  // namespace mib
