// BVH reader: valid fixtures (layouts, line ends, number forms), malformed fixtures (exact
// messages with line and column), limits, and the headline counts of the real data files.
#include <gtest/gtest.h>

#include <cmath>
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

using test::data_path;
using test::fixture_path;

Quat euler_degrees(double a, double b, double c, const char* order_name) {
  EulerOrder order;
  EXPECT_TRUE(EulerOrder::parse(order_name, &order));
  return quat_from_euler(Vec3(degrees_to_radians(a), degrees_to_radians(b), degrees_to_radians(c)),
                         order);
}

void expect_rotation(const Quat& actual, const Quat& expected) {
  EXPECT_LT(quat_angle_between(actual, expected), 1e-12)
      << "actual " << actual.coeffs().transpose() << ", expected " << expected.coeffs().transpose();
}

void expect_vec(const Vec3& actual, const Vec3& expected, double tolerance = 1e-12) {
  EXPECT_LT((actual - expected).cwiseAbs().maxCoeff(), tolerance)
      << "actual " << actual.transpose() << ", expected " << expected.transpose();
}

TEST(BvhReader, ReadsSimpleFile) {
  const Clip clip = read_bvh(fixture_path("bvh/simple.bvh"));
  EXPECT_EQ(clip.validate(), "");
  const Skeleton& skeleton = clip.skeleton;
  ASSERT_EQ(skeleton.num_joints(), 4);
  const std::vector<std::string> names = {"Hips", "Spine", "Head", "LeftLeg"};
  const std::vector<int> parents = {-1, 0, 1, 0};
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(skeleton.joint(j).name, names[j]);
    EXPECT_EQ(skeleton.joint(j).parent, parents[j]);
  }
  expect_vec(skeleton.joint(0).offset, Vec3(0, 90, 0));
  expect_vec(skeleton.joint(3).offset, Vec3(10, -5, 0));
  EXPECT_FALSE(skeleton.joint(0).end_site.has_value());
  EXPECT_FALSE(skeleton.joint(1).end_site.has_value());
  ASSERT_TRUE(skeleton.joint(2).end_site.has_value());
  expect_vec(*skeleton.joint(2).end_site, Vec3(0, 8, 0));
  ASSERT_TRUE(skeleton.joint(3).end_site.has_value());
  expect_vec(*skeleton.joint(3).end_site, Vec3(0, -40, 0));
  const std::vector<Channel> root_channels = {Channel::kXposition, Channel::kYposition,
                                              Channel::kZposition, Channel::kZrotation,
                                              Channel::kYrotation, Channel::kXrotation};
  EXPECT_EQ(skeleton.joint(0).channels, root_channels);
  const std::vector<Channel> zyx = {Channel::kZrotation, Channel::kYrotation, Channel::kXrotation};
  EXPECT_EQ(skeleton.joint(1).channels, zyx);

  ASSERT_EQ(clip.num_frames(), 3);
  EXPECT_DOUBLE_EQ(clip.frame_time, 0.0333333);
  const Pose& pose = clip.frames[1];
  expect_vec(pose.translations[0], Vec3(1.5, 90.5, 2.5));
  expect_vec(pose.translations[1], Vec3(0, 10, 0));  // no position channels: the offset
  expect_rotation(pose.rotations[0], euler_degrees(10, 20, 30, "ZYX"));
  expect_rotation(pose.rotations[1], euler_degrees(-5, 0, 5, "ZYX"));
  expect_rotation(pose.rotations[2], euler_degrees(0, 90, 0, "ZYX"));
  expect_rotation(pose.rotations[3], euler_degrees(15, 0, 0, "ZYX"));
  expect_rotation(clip.frames[2].rotations[0], euler_degrees(90, 0, 0, "ZYX"));

  // Frame 0 has no rotation: the head sits straight above the root position.
  const GlobalPose global = forward_kinematics(skeleton, clip.frames[0]);
  expect_vec(global.positions[2], Vec3(1, 120, 2));
  expect_vec(end_site_position(skeleton, global, 3), Vec3(11, 45, 2));
}

TEST(BvhReader, RotationsComposeInChannelOrderLikeQuatFromAxisAngle) {
  // Frame 2's root: Zrotation 90 then the others 0; the spine: Yrotation -45. Compare the reader's
  // own composition with the core functions channel by channel.
  const Clip clip = read_bvh(fixture_path("bvh/simple.bvh"));
  const Quat expected = quat_from_axis_angle(2, degrees_to_radians(1)) *
                        quat_from_axis_angle(1, degrees_to_radians(2)) *
                        quat_from_axis_angle(0, degrees_to_radians(3));
  expect_rotation(clip.frames[2].rotations[2], expected);
  // Z rotation by 90 degrees maps +X to +Y.
  expect_vec(clip.frames[2].rotations[0] * Vec3::UnitX(), Vec3::UnitY());
}

TEST(BvhReader, ReadsCrlfTabsScientificNotationAndZxyOrder) {
  const Clip clip = read_bvh(fixture_path("bvh/crlf_tabs_zxy.bvh"));
  EXPECT_EQ(clip.validate(), "");
  ASSERT_EQ(clip.skeleton.num_joints(), 2);
  EXPECT_EQ(clip.skeleton.joint(0).name, "Pelvis");
  EXPECT_EQ(clip.skeleton.joint(1).name, "Tail");
  expect_vec(clip.skeleton.joint(0).offset, Vec3(0, 100, -0.25));
  expect_vec(clip.skeleton.joint(1).offset, Vec3(-15, 0, 0));
  expect_vec(*clip.skeleton.joint(1).end_site, Vec3(-10, 0, 0));
  EXPECT_DOUBLE_EQ(clip.frame_time, 0.0166667);
  ASSERT_EQ(clip.num_frames(), 2);
  expect_vec(clip.frames[0].translations[0], Vec3(15, 100, -0.25));
  expect_rotation(clip.frames[0].rotations[0], euler_degrees(30, -45, 60, "ZXY"));
  expect_rotation(clip.frames[0].rotations[1], euler_degrees(1e-3, 2, 3, "ZXY"));
  expect_rotation(clip.frames[1].rotations[0], Quat::Identity());
}

TEST(BvhReader, ReadsAnyChannelCountAndOrder) {
  const Clip clip = read_bvh(fixture_path("bvh/channels.bvh"));
  EXPECT_EQ(clip.validate(), "");
  const Skeleton& skeleton = clip.skeleton;
  ASSERT_EQ(skeleton.num_joints(), 5);
  EXPECT_EQ(skeleton.joint(0).channels.size(), 3u);
  EXPECT_TRUE(skeleton.joint(1).channels.empty());
  EXPECT_EQ(skeleton.joint(2).channels, std::vector<Channel>{Channel::kYrotation});
  EXPECT_EQ(skeleton.joint(3).channels.size(), 2u);
  EXPECT_EQ(skeleton.joint(4).channels.size(), 7u);
  ASSERT_EQ(clip.num_frames(), 2);

  const Pose& pose = clip.frames[1];  // 4 5 6 | - | 45 | 30 2.5 | 10 20 30 1 11 2 15
  expect_vec(pose.translations[0], Vec3(4, 5, 6));
  expect_rotation(pose.rotations[0], Quat::Identity());  // positions only
  expect_vec(pose.translations[1], Vec3(0, 10, 0));
  expect_rotation(pose.rotations[1], Quat::Identity());  // no channels at all
  expect_rotation(pose.rotations[2], quat_from_axis_angle(1, degrees_to_radians(45)));
  expect_rotation(pose.rotations[3], quat_from_axis_angle(0, degrees_to_radians(30)));
  expect_vec(pose.translations[3], Vec3(0, 10, 2.5));  // only Z is animated
  // Seven channels: Z Y X rotations, a position, then a second Z rotation composed last.
  expect_rotation(pose.rotations[4], euler_degrees(10, 20, 30, "ZYX") *
                                         quat_from_axis_angle(2, degrees_to_radians(15)));
  expect_vec(pose.translations[4], Vec3(1, 11, 2));
}

TEST(BvhReader, AcceptsLenientSpacingAndSpellings) {
  // Keywords in other cases, "Frames :" split from its colon, a leading '+', braces on the name
  // line, a name with an inner space, a byte-order mark, no trailing newline.
  const std::string text =
      "\xEF\xBB\xBFhierarchy\nROOT Left Hip {\n OFFSET +1 2 3 CHANNELS 1 xrotation\n"
      " end site { OFFSET 0 1 0 } }\nMotion\nFrames : 1\nFrame Time : 1e-2\n   +90   ";
  const Clip clip = parse_bvh(text, "inline");
  ASSERT_EQ(clip.skeleton.num_joints(), 1);
  EXPECT_EQ(clip.skeleton.joint(0).name, "Left Hip");
  expect_vec(clip.skeleton.joint(0).offset, Vec3(1, 2, 3));
  EXPECT_DOUBLE_EQ(clip.frame_time, 0.01);
  ASSERT_EQ(clip.num_frames(), 1);
  expect_rotation(clip.frames[0].rotations[0], quat_from_axis_angle(0, degrees_to_radians(90)));
}

TEST(BvhReader, AcceptsZeroFrames) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n}\n"
      "MOTION\nFrames: 0\nFrame Time: 0.1\n\n";
  const Clip clip = parse_bvh(text, "inline");
  EXPECT_EQ(clip.num_frames(), 0);
}

TEST(BvhReader, ReadsFramesOfAClipWithoutChannels) {
  // With no channel at all, every frame is an empty line.
  const std::string text =
      "HIERARCHY\nROOT A\n{\nOFFSET 0 1 0\nCHANNELS 0\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n\n\n";
  const Clip clip = parse_bvh(text, "inline");
  ASSERT_EQ(clip.num_frames(), 2);
  expect_vec(clip.frames[1].translations[0], Vec3(0, 1, 0));
}

struct MalformedCase {
  const char* file;
  int line;
  int column;
  const char* message;
};

class BvhReaderMalformed : public testing::TestWithParam<MalformedCase> {};

TEST_P(BvhReaderMalformed, RejectsWithPosition) {
  const MalformedCase& expected = GetParam();
  const std::string path = fixture_path(std::string("bvh/malformed/") + expected.file);
  try {
    read_bvh(path);
    FAIL() << "no error for " << expected.file;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), expected.line);
    EXPECT_EQ(e.column(), expected.column);
    EXPECT_EQ(e.message(), expected.message);
    EXPECT_EQ(std::string(e.what()), path + ":" + std::to_string(expected.line) + ":" +
                                         std::to_string(expected.column) + ": " + expected.message);
  }
}

const MalformedCase kMalformedCases[] = {
    {"empty.bvh", 1, 1, "empty input: expected HIERARCHY"},
    {"missing_hierarchy.bvh", 1, 1, "expected HIERARCHY, found \"ROOT\""},
    {"missing_root.bvh", 2, 1, "expected ROOT after HIERARCHY, found \"JOINT\""},
    {"missing_open_brace.bvh", 7, 3, "expected '{' after JOINT name, found \"OFFSET\""},
    {"missing_close_brace.bvh", 15, 1, "expected '}' to close joint \"Hips\", found \"MOTION\""},
    {"unclosed_at_eof.bvh", 15, 1, "expected '}' to close joint \"Hips\", found end of file"},
    {"extra_close_brace.bvh", 16, 1, "unbalanced '}': no joint block is open"},
    {"joint_outside_block.bvh", 16, 1, "JOINT outside a joint block"},
    {"end_site_with_child.bvh", 13, 4, "End Site cannot have children, found \"JOINT\""},
    {"duplicate_joint_name.bvh", 6, 8, "duplicate joint name \"Hips\""},
    {"unknown_channel.bvh", 9, 24, "unknown channel name \"Wrotation\""},
    {"too_few_channel_names.bvh", 10, 3, "expected 3 channel names after CHANNELS, found 2"},
    {"inf_offset.bvh", 8, 12, "expected a finite number, found \"inf\""},
    {"missing_motion.bvh", 16, 1, "expected MOTION, found \"Frames:\""},
    {"bad_frame_count.bvh", 17, 9, "expected a frame count after \"Frames:\", found \"abc\""},
    {"absurd_frame_count.bvh", 17, 9, "frame count 100000000000 exceeds the limit of 50000000"},
    {"zero_frame_time.bvh", 18, 13, "expected a positive frame time, found \"0\""},
    {"truncated.bvh", 21, 1, "expected 3 frames, found 2"},
    {"extra_frames.bvh", 20, 1, "expected end of file after 1 frame, found \"1\""},
    {"too_few_values.bvh", 20, 16, "expected 9 channel values on frame 2, found 8"},
    {"too_few_values_crlf.bvh", 20, 16, "expected 9 channel values on frame 2, found 8"},
    {"too_many_values.bvh", 19, 19, "expected 9 channel values on frame 1, found 11"},
    {"non_numeric.bvh", 20, 7, "expected a number, found \"abc\""},
    {"nan_value.bvh", 19, 5, "expected a finite number, found \"nan\""},
};

INSTANTIATE_TEST_SUITE_P(Fixtures, BvhReaderMalformed, testing::ValuesIn(kMalformedCases),
                         [](const testing::TestParamInfo<MalformedCase>& param_info) {
                           std::string name = param_info.param.file;
                           name = name.substr(0, name.find('.'));
                           return name;
                         });

// Inline cases: the message of a ParseError on `text` (source "in"), or "" if it parsed.
std::string error_of(const std::string& text, const BvhReadOptions& options = {}) {
  try {
    parse_bvh(text, "in", options);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

const char kHeader[] =
    "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 2 Xposition Zrotation\n}\nMOTION\n";

TEST(BvhReader, RejectsBadMotionSections) {
  const std::string h = kHeader;  // the motion starts on line 8
  EXPECT_EQ(error_of(h + "Frames: -1\nFrame Time: 1\n"),
            "in:8:9: expected a frame count after \"Frames:\", found \"-1\"");
  EXPECT_EQ(error_of(h + "Frames: 1\nFrame Time: -0.5\n1 2\n"),
            "in:9:13: expected a positive frame time, found \"-0.5\"");
  EXPECT_EQ(error_of(h + "Frames: 1\nFrame Time: inf\n1 2\n"),
            "in:9:13: expected a finite number, found \"inf\"");
  EXPECT_EQ(error_of(h + "Frames: 1\nFrame Time: 0.1 1 2\n"),
            "in:9:17: expected end of line after the frame time, found \"1\"");
  EXPECT_EQ(error_of(h + "Frames: 1\nFrames Time: 0.1\n1 2\n"),
            "in:9:1: expected \"Frame Time:\" after the frame count, found \"Frames\"");
  EXPECT_EQ(error_of(h + "Frame Time: 0.1\n"),
            "in:8:1: expected \"Frames:\" after MOTION, found \"Frame\"");
  // A value wrapped onto the next line is a short frame, not a continuation.
  EXPECT_EQ(error_of(h + "Frames: 2\nFrame Time: 0.1\n1\n2\n3 4\n"),
            "in:10:2: expected 2 channel values on frame 1, found 1");
  // A blank line in the middle of the motion is an empty frame...
  EXPECT_EQ(error_of(h + "Frames: 2\nFrame Time: 0.1\n\n1 2\n"),
            "in:10:1: expected 2 channel values on frame 1, found 0");
  // ... but blank lines at the end are a truncated file.
  EXPECT_EQ(error_of(h + "Frames: 3\nFrame Time: 0.1\n1 2\n3 4\n\n  \n"),
            "in:14:1: expected 3 frames, found 2");
  EXPECT_EQ(error_of(h + "Frames: 1\nFrame Time: 0.1\n1 2abc\n"),
            "in:10:3: expected a number, found \"2abc\"");
  EXPECT_EQ(error_of(h + "Frames: 1\nFrame Time: 0.1\n1 1e999\n"),
            "in:10:3: expected a finite number, found \"1e999\"");
  EXPECT_EQ(error_of(h + "Frames: 1\nFrame Time: 0.1\n1 -nan\n"),
            "in:10:3: expected a finite number, found \"-nan\"");
  EXPECT_EQ(error_of(h + "Frames: 1\nFrame Time: 0.1\n1 2\n\n3 4\n"),
            "in:12:1: expected end of file after 1 frame, found \"3\"");
  // Values too small for a double are zero, not an error.
  EXPECT_EQ(error_of(h + "Frames: 1\nFrame Time: 0.1\n1e-400 2\n"), "");
}

TEST(BvhReader, RejectsBadHierarchies) {
  EXPECT_EQ(error_of(" \n\t\r\n"), "in:3:1: empty input: expected HIERARCHY");
  EXPECT_EQ(error_of("HIERARCHY\nROOT\n{\n"), "in:2:5: expected a joint name after ROOT");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A B\n"),
            "in:3:1: expected '{' after ROOT name, found end of file");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\n{\nOFFSET 0 0\n}\n"),
            "in:5:1: expected a number after OFFSET, found \"}\"");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nOFFSET 0 0 0\n}\n"),
            "in:5:1: duplicate OFFSET in joint \"A\"");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\n{\nCHANNELS 0\n}\n"),
            "in:5:1: expected OFFSET in joint \"A\" before '}'");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS x\n}\n"),
            "in:5:10: expected a channel count after CHANNELS, found \"x\"");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nROOT B\n}\n"),
            "in:5:1: expected OFFSET, CHANNELS, JOINT, End Site or '}' in joint \"A\", found "
            "\"ROOT\"");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nEnd Site\n{\nOFFSET 0 0 0\n}\n"
                     "End Site\n{\nOFFSET 0 0 0\n}\n}\n"),
            "in:9:1: joint \"A\" has more than one End Site");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nEnd Point\n"),
            "in:5:5: expected \"Site\" after \"End\", found \"Point\"");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\x01Z\n{\n"),
            "in:2:7: unexpected control character in joint name \"A\\x01Z\"");
  EXPECT_EQ(error_of("HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\n}\nROOT B\n"),
            "in:6:1: expected MOTION, found \"ROOT\"");
  // Long junk is cut short in the message.
  EXPECT_EQ(error_of(std::string(100, 'x')),
            "in:1:1: expected HIERARCHY, found \"" + std::string(40, 'x') + "...\"");
}

TEST(BvhReader, EnforcesLimitsBeforeAllocating) {
  const std::string text = read_file(fixture_path("bvh/tiny.bvh"));
  BvhReadOptions options;
  options.max_joints = 1;
  EXPECT_EQ(error_of(text, options), "in:6:8: too many joints (the limit is 1)");
  options = {};
  options.max_frames = 1;
  EXPECT_EQ(error_of(text, options), "in:17:9: frame count 2 exceeds the limit of 1");
  options = {};
  options.max_values = 17;
  EXPECT_EQ(error_of(text, options), "in:17:9: 2 frames of 9 values exceed the limit of 17 values");
  options.max_values = 8;
  EXPECT_EQ(error_of(text, options), "in:9:3: too many channels (the limit is 8 values)");
  // A huge frame count on a short file fails as truncated, without reserving for the count.
  const std::string huge = std::string(kHeader) + "Frames: 40000000\nFrame Time: 0.1\n1 2\n";
  EXPECT_EQ(error_of(huge), "in:11:1: expected 40000000 frames, found 1");
}

TEST(BvhReader, ReportsMissingFile) {
  const std::string path = fixture_path("bvh/does_not_exist.bvh");
  try {
    read_bvh(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot open " + path + ": No such file or directory");
  }
}

// The headline numbers of three real files, one per data set.
struct DataFileCase {
  const char* relative;
  int joints;
  int frames;
  double fps;
};

class BvhReaderData : public testing::TestWithParam<DataFileCase> {};

TEST_P(BvhReaderData, ReportsExpectedCounts) {
  const DataFileCase& expected = GetParam();
  MIB_REQUIRE_DATA(expected.relative);
  const Clip clip = read_bvh(data_path(expected.relative));
  EXPECT_EQ(clip.skeleton.num_joints(), expected.joints);
  EXPECT_EQ(clip.num_frames(), expected.frames);
  EXPECT_NEAR(clip.fps(), expected.fps, 0.01);
  EXPECT_EQ(clip.validate(), "");
}

INSTANTIATE_TEST_SUITE_P(
    DataRoot, BvhReaderData,
    testing::Values(DataFileCase{"bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh", 22,
                                 195, 30.0},
                    DataFileCase{"lafan1/full/walk4_subject1.bvh", 22, 4918, 30.0},
                    DataFileCase{"mann-dog/D1_001_KAN01_001.bvh", 21, 1531, 60.0}),
    [](const testing::TestParamInfo<DataFileCase>& param_info) {
      return std::string(param_info.index == 0   ? "bandai_namco"
                         : param_info.index == 1 ? "lafan1"
                                                 : "mann_dog");
    });

}  // namespace
}  // namespace mib
