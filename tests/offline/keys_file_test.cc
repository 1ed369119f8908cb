// Keys files: partial keys (pinned joints, end effectors, keys without a pose), the lines keys
// start on, and the checks of every field of a key.
#include "mib/offline/keys_file.h"

#include <gtest/gtest.h>

#include <string>

#include "mib/offline/error.h"

namespace mib {
namespace {

const char* kPartial = R"({
  "start": {"clip": "walk.bvh", "frame": 45},
  "keys": [
    {"clip": "run.bvh", "frame": 30, "time": 1.5},
    {"clip": "walk.bvh", "frame": 12, "time": 3.0,
     "place": {"position": [0.0, 4.0], "relative": true},
     "joints": ["Hips", "Foot_L", "Foot_R"],
     "effectors": {"Hand_R": [-0.3, 1.2, 4.4]}},

    {"time": 4.0, "place": {"position": [1.0, 5.0]}, "effectors": {"Hand_L": [1.2, 0.9, 5.3]}}
  ]
})";

TEST(KeysFile, ReadsPartialKeysAndTheirLines) {
  const KeysFile file = parse_keys_file(kPartial, "/tmp/k/keys.json");
  ASSERT_EQ(file.keys.size(), 3u);
  const KeySpec& full = file.keys[0];
  EXPECT_TRUE(full.has_pose());
  EXPECT_FALSE(full.partial());
  EXPECT_EQ(full.line, 4);
  EXPECT_TRUE(full.effectors.empty());

  const KeySpec& pinned = file.keys[1];
  EXPECT_EQ(pinned.line, 5);
  EXPECT_TRUE(pinned.partial());
  EXPECT_EQ(pinned.pose.clip, "/tmp/k/walk.bvh");
  ASSERT_TRUE(pinned.joints.has_value());
  EXPECT_EQ(*pinned.joints, (std::vector<std::string>{"Hips", "Foot_L", "Foot_R"}));
  ASSERT_EQ(pinned.effectors.size(), 1u);
  EXPECT_EQ(pinned.effectors[0].joint, "Hand_R");
  EXPECT_EQ(pinned.effectors[0].x, -0.3);
  EXPECT_EQ(pinned.effectors[0].y, 1.2);
  EXPECT_EQ(pinned.effectors[0].z, 4.4);

  const KeySpec& free = file.keys[2];
  EXPECT_EQ(free.line, 10);
  EXPECT_FALSE(free.has_pose());
  EXPECT_TRUE(free.partial());
  EXPECT_FALSE(free.joints.has_value());
  ASSERT_TRUE(free.place.has_value());
  EXPECT_EQ(free.effectors.size(), 1u);
}

TEST(KeysFile, KeysOnOneLineAndEmptyLists) {
  const KeysFile file = parse_keys_file(
      R"({"start": {"clip": "a.bvh", "frame": 1}, "keys": [{"clip": "a.bvh", "frame": 2, "time": 1,
      "joints": []}, {"time": 2, "place": {"position": [0, 1]}, "effectors": {}}]})",
      "keys.json");
  ASSERT_EQ(file.keys.size(), 2u);
  EXPECT_EQ(file.keys[0].line, 1);
  EXPECT_EQ(file.keys[1].line, 2);
  // "joints": [] pins nothing: the pose only guides the motion.
  EXPECT_TRUE(file.keys[0].partial());
  EXPECT_TRUE(file.keys[0].joints->empty());
  EXPECT_TRUE(file.keys[1].effectors.empty());
}

std::string error_of(const std::string& key) {
  const std::string text =
      "{\"start\": {\"clip\": \"a.bvh\", \"frame\": 1},\n\"keys\": [\n" + key + "\n]}";
  try {
    parse_keys_file(text, "keys.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(KeysFile, BadPartialKeysNameTheKeyAndLine) {
  EXPECT_EQ(error_of(R"({"time": 1, "effectors": {"Hand_R": [0, 1, 0]}})"),
            "keys.json:3: keys[0]: a key without \"clip\" and \"frame\" needs \"place\" (where "
            "the character is at that time)");
  EXPECT_EQ(error_of(R"({"time": 1, "place": {"position": [0, 1]}, "joints": ["Hips"]})"),
            "keys.json:3: keys[0].joints: \"joints\" picks joints of the key's pose: give \"clip\" "
            "and \"frame\" too");
  EXPECT_EQ(error_of(R"({"clip": "a.bvh", "frame": 2, "time": 1, "joints": "Hips"})"),
            "keys.json:3: keys[0].joints: expected an array of joint names, got \"Hips\"");
  EXPECT_EQ(error_of(R"({"clip": "a.bvh", "frame": 2, "time": 1, "joints": ["Hips", "Hips"]})"),
            "keys.json:3: keys[0].joints[1]: joint \"Hips\" is listed twice");
  EXPECT_EQ(error_of(R"({"clip": "a.bvh", "frame": 2, "time": 1, "joints": [""]})"),
            "keys.json:3: keys[0].joints[0]: expected a non-empty string, got \"\"");
  EXPECT_EQ(error_of(R"({"clip": "a.bvh", "frame": 2, "time": 1, "effectors": ["Hand_R"]})"),
            "keys.json:3: keys[0].effectors: expected an object of joint names to [x, y, z] in "
            "metres, got [\"Hand_R\"]");
  EXPECT_EQ(
      error_of(R"({"clip": "a.bvh", "frame": 2, "time": 1, "effectors": {"Hand_R": [0, 1]}})"),
      "keys.json:3: keys[0].effectors.Hand_R: expected [x, y, z] in metres, got [0,1]");
  EXPECT_EQ(
      error_of(
          R"({"clip": "a.bvh", "frame": 2, "time": 1, "effectors": {"Hand_R": [0, 1e999, 0]}})"),
      "keys.json: invalid JSON: number overflow parsing '1e999' (numbers must be finite)");
  EXPECT_EQ(
      error_of(R"({"clip": "a.bvh", "frame": 2, "time": 1, "effectors": {"Hand_R": [0, "1", 0]}})"),
      "keys.json:3: keys[0].effectors.Hand_R[1]: expected a number, got \"1\"");
  EXPECT_EQ(error_of(R"({"clip": "a.bvh", "frame": 2, "time": 1, "joints": ["Hand_R"],
                        "effectors": {"Hand_R": [0, 1, 0]}})"),
            "keys.json:3: keys[0].effectors.Hand_R: \"Hand_R\" is also in \"joints\": a joint is "
            "pinned to the pose or to a point, not both");
  EXPECT_EQ(error_of(R"({"frame": 2, "time": 1})"), "keys.json:3: keys[0]: missing \"clip\"");
  EXPECT_EQ(error_of(R"({"clip": "a.bvh", "frame": 2, "time": 1, "pinned": []})"),
            "keys.json:3: keys[0]: unknown key \"pinned\" (expected one of clip, frame, mirror, "
            "time, place, style, joints, effectors)");
}

TEST(KeysFile, TheSecondKeysErrorsNameItsLine) {
  const std::string message = error_of(
      "{\"clip\": \"a.bvh\", \"frame\": 2, \"time\": 1},\n"
      "{\"clip\": \"a.bvh\", \"frame\": 3, \"time\": 0.5}");
  EXPECT_EQ(message.rfind("keys.json:4: keys[1].time: expected a time after keys[0]", 0), 0u)
      << message;
}

}  // namespace
}  // namespace mib
