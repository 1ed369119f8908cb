// Skeleton profiles: JSON round trip, override semantics, every error message, validation, and
// automatic derivation (on committed fixtures and on the three data-root skeletons, whose derived
// profiles must equal the shipped profiles/*.json).
#include "mib/core/profile.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "mib/core/clip.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/profile_io.h"
#include "test_support.h"

namespace mib {
namespace {

std::string shipped_profile_path(const std::string& name) {
  return std::string(MIB_SOURCE_DIR) + "/profiles/" + name + ".json";
}

// Every field, including those format_profile leaves out for the other facing method.
void expect_same_profile(const SkeletonProfile& a, const SkeletonProfile& b) {
  EXPECT_EQ(format_profile(a), format_profile(b));
  EXPECT_EQ(a.left_hip, b.left_hip);
  EXPECT_EQ(a.right_hip, b.right_hip);
  EXPECT_EQ(a.left_shoulder, b.left_shoulder);
  EXPECT_EQ(a.right_shoulder, b.right_shoulder);
  EXPECT_EQ(a.neck, b.neck);
}

SkeletonProfile lafan_like_profile() {
  SkeletonProfile p;
  p.name = "lafan1";
  p.root_bone = "Hips";
  p.facing = FacingMethod::kHipsAndShoulders;
  p.left_hip = "LeftUpLeg";
  p.right_hip = "RightUpLeg";
  p.left_shoulder = "LeftArm";
  p.right_shoulder = "RightArm";
  p.contacts = {{"Hips", false, 0.15, 1.0},
                {"LeftHand", false, 0.15, 1.0},
                {"RightHand", false, 0.15, 1.0},
                {"LeftFoot", false, 0.15, 1.0},
                {"RightFoot", false, 0.15, 1.0}};
  p.mirror_pairs = {{"LeftUpLeg", "RightUpLeg"},
                    {"LeftFoot", "RightFoot"},
                    {"LeftArm", "RightArm"},
                    {"LeftHand", "RightHand"}};
  p.mirror_axis = 0;
  p.unit_scale = 0.01;
  p.frame_rate = 30.0;
  return p;
}

SkeletonProfile dog_like_profile() {
  SkeletonProfile p;
  p.name = "dog";
  p.root_bone = "Hips";
  p.facing = FacingMethod::kNeckHips;
  p.neck = "Neck";
  p.contacts = {{"LeftHand", true, 1.0 / 30.0, 1.0}, {"RightHand", true, 1.0 / 30.0, 1.0}};
  p.mirror_pairs = {{"LeftHand", "RightHand"}};
  p.mirror_axis = 2;
  p.unit_scale = 0.0254;
  p.frame_rate = 59.94;
  return p;
}

// A minimal LaFAN1-named skeleton: Hips, Spine, Neck and the four limbs.
Skeleton lafan_like_skeleton() {
  std::vector<Joint> joints;
  const auto add = [&](const std::string& name, int parent, Vec3 offset, bool end_site = false) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    if (end_site) j.end_site = Vec3(0, -5, 0);
    joints.push_back(j);
    return static_cast<int>(joints.size()) - 1;
  };
  const int hips = add("Hips", -1, Vec3(0, 95, 0));
  const int spine = add("Spine", hips, Vec3(0, 30, 0));
  add("Neck", spine, Vec3(0, 25, 0), true);
  for (const auto& [side, x] : {std::pair{"Left", 1.0}, std::pair{"Right", -1.0}}) {
    const std::string s = side;
    int j = add(s + "UpLeg", hips, Vec3(x * 9, -4, 0));
    j = add(s + "Leg", j, Vec3(0, -43, 0));
    add(s + "Foot", j, Vec3(0, -42, 0), true);
    j = add(s + "Arm", spine, Vec3(x * 16, 20, 0));
    j = add(s + "ForeArm", j, Vec3(x * 28, 0, 0));
    add(s + "Hand", j, Vec3(x * 25, 0, 0), true);
  }
  return Skeleton(joints);
}

std::string error_of(const std::string& text, const SkeletonProfile& base = {}) {
  try {
    parse_profile(text, "t.json", base);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// ---------------------------------------------------------------------------------------------
// Formatting and round trip

TEST(ProfileJson, RoundTripsEveryFieldOfABiped) {
  const SkeletonProfile p = lafan_like_profile();
  expect_same_profile(parse_profile(format_profile(p), "p.json"), p);
}

TEST(ProfileJson, RoundTripsEveryFieldOfAQuadruped) {
  const SkeletonProfile p = dog_like_profile();
  const SkeletonProfile q = parse_profile(format_profile(p), "p.json");
  expect_same_profile(q, p);
  EXPECT_EQ(q.contacts[0].height_threshold, 1.0 / 30.0);  // shortest round-trip digits, exactly
  EXPECT_EQ(q.frame_rate, 59.94);
}

TEST(ProfileJson, RoundTripsNamesThatNeedEscaping) {
  SkeletonProfile p = lafan_like_profile();
  p.name = "quote \" backslash \\ tab \t é";
  p.root_bone = "mixamorig:Hips";
  const SkeletonProfile q = parse_profile(format_profile(p), "p.json");
  EXPECT_EQ(q.name, p.name);
  EXPECT_EQ(q.root_bone, p.root_bone);
}

TEST(ProfileJson, FormatHasTheDocumentedLayoutAndKeyOrder) {
  SkeletonProfile p;
  p.name = "tiny";
  p.root_bone = "Hips";
  p.facing = FacingMethod::kNeckHips;
  p.neck = "Neck";
  p.contacts = {{"Paw", true, 0.05, 1.0}};
  p.mirror_pairs = {{"L", "R"}};
  p.unit_scale = 0.01;
  p.frame_rate = 60.0;
  EXPECT_EQ(format_profile(p),
            "{\n"
            "  \"name\": \"tiny\",\n"
            "  \"root_bone\": \"Hips\",\n"
            "  \"facing\": {\n"
            "    \"method\": \"neck_hips\",\n"
            "    \"neck\": \"Neck\"\n"
            "  },\n"
            "  \"contacts\": [\n"
            "    {\"bone\": \"Paw\", \"end_site\": true, \"height\": 0.05, \"velocity\": 1.0}\n"
            "  ],\n"
            "  \"mirror_pairs\": [\n"
            "    [\"L\", \"R\"]\n"
            "  ],\n"
            "  \"mirror_axis\": \"x\",\n"
            "  \"unit_scale\": 0.01,\n"
            "  \"frame_rate\": 60\n"
            "}\n");
}

TEST(ProfileJson, FormatsEmptyListsCompactly) {
  SkeletonProfile p = lafan_like_profile();
  p.contacts.clear();
  p.mirror_pairs.clear();
  const std::string text = format_profile(p);
  EXPECT_NE(text.find("\"contacts\": [],\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\"mirror_pairs\": [],\n"), std::string::npos) << text;
  expect_same_profile(parse_profile(text, "p.json"), p);
}

TEST(ProfileJson, FormatIsAFixedPoint) {
  const std::string once = format_profile(dog_like_profile());
  EXPECT_EQ(format_profile(parse_profile(once, "p.json")), once);
}

TEST(ProfileJson, WriteIsAtomicAndReadsBack) {
  const std::filesystem::path dir = std::filesystem::path(MIB_BINARY_DIR) / "profile_test_write";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "p.json").string();
  write_profile(dog_like_profile(), path);
  write_profile(lafan_like_profile(), path);  // replaces the existing file
  expect_same_profile(read_profile(path), lafan_like_profile());
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1) << "a temporary file was left behind";
  std::filesystem::remove_all(dir);
}

TEST(ProfileJson, ReadNamesTheFileInErrors) {
  const std::filesystem::path dir = std::filesystem::path(MIB_BINARY_DIR) / "profile_test_read";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "bad.json").string();
  write_file_atomically(path, "{\"unit_scale\": \"cm\"}");
  try {
    read_profile(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": \"unit_scale\": expected a positive number, found \"cm\"");
  }
  EXPECT_THROW(read_profile((dir / "missing.json").string()), Error);
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Override semantics

TEST(ProfileOverride, EmptyObjectKeepsTheBase) {
  expect_same_profile(parse_profile("{}", "o.json", dog_like_profile()), dog_like_profile());
}

TEST(ProfileOverride, AbsentKeysKeepTheirBaseValues) {
  const SkeletonProfile base = lafan_like_profile();
  const SkeletonProfile p = parse_profile(R"({"unit_scale": 1, "frame_rate": 60})", "o.json", base);
  SkeletonProfile expected = base;
  expected.unit_scale = 1.0;
  expected.frame_rate = 60.0;
  expect_same_profile(p, expected);
}

TEST(ProfileOverride, FacingKeysOverrideOneByOne) {
  const SkeletonProfile base = lafan_like_profile();
  const SkeletonProfile p =
      parse_profile(R"({"facing": {"left_hip": "LHip", "right_hip": "RHip"}})", "o.json", base);
  EXPECT_EQ(p.facing, FacingMethod::kHipsAndShoulders);
  EXPECT_EQ(p.left_hip, "LHip");
  EXPECT_EQ(p.right_hip, "RHip");
  EXPECT_EQ(p.left_shoulder, "LeftArm");
  EXPECT_EQ(p.right_shoulder, "RightArm");
}

TEST(ProfileOverride, FacingMethodCanSwitch) {
  const SkeletonProfile p = parse_profile(R"({"facing": {"method": "neck_hips", "neck": "Neck"}})",
                                          "o.json", lafan_like_profile());
  EXPECT_EQ(p.facing, FacingMethod::kNeckHips);
  EXPECT_EQ(p.neck, "Neck");
}

TEST(ProfileOverride, ContactsReplaceTheListAndInheritThresholdsByBone) {
  SkeletonProfile base = lafan_like_profile();
  base.contacts[3] = {"LeftFoot", true, 0.2, 0.7};
  const SkeletonProfile p =
      parse_profile(R"({"contacts": [{"bone": "LeftFoot", "height": 0.1}, {"bone": "LeftToe"}]})",
                    "o.json", base);
  ASSERT_EQ(p.contacts.size(), 2u);
  EXPECT_EQ(p.contacts[0].bone, "LeftFoot");
  EXPECT_TRUE(p.contacts[0].end_site);               // inherited
  EXPECT_EQ(p.contacts[0].height_threshold, 0.1);    // overridden
  EXPECT_EQ(p.contacts[0].velocity_threshold, 0.7);  // inherited
  const ContactBone defaults;
  EXPECT_EQ(p.contacts[1].bone, "LeftToe");  // new bone: struct defaults
  EXPECT_EQ(p.contacts[1].end_site, defaults.end_site);
  EXPECT_EQ(p.contacts[1].height_threshold, defaults.height_threshold);
  EXPECT_EQ(p.contacts[1].velocity_threshold, defaults.velocity_threshold);
}

TEST(ProfileOverride, MirrorPairsReplaceTheList) {
  const SkeletonProfile p = parse_profile(R"({"mirror_pairs": [["a", "b"]], "mirror_axis": "z"})",
                                          "o.json", lafan_like_profile());
  ASSERT_EQ(p.mirror_pairs.size(), 1u);
  EXPECT_EQ(p.mirror_pairs[0], (std::pair<std::string, std::string>{"a", "b"}));
  EXPECT_EQ(p.mirror_axis, 2);
}

TEST(ProfileOverride, EmptyArraysClearLists) {
  const SkeletonProfile p =
      parse_profile(R"({"contacts": [], "mirror_pairs": []})", "o.json", lafan_like_profile());
  EXPECT_TRUE(p.contacts.empty());
  EXPECT_TRUE(p.mirror_pairs.empty());
}

TEST(ProfileOverride, CommentsAreAllowed) {
  const SkeletonProfile p =
      parse_profile("// feet are bigger on this rig\n{\"unit_scale\": 1 /* metres */}", "o.json",
                    lafan_like_profile());
  EXPECT_EQ(p.unit_scale, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Parse errors, each with its exact message

TEST(ProfileErrors, SyntaxErrorHasLineAndColumn) {
  const std::string text = "{\n  \"name\": \"x\",\n  \"root_bone\": }\n";
  try {
    parse_profile(text, "t.json");
    FAIL() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), "t.json");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), 16);  // the '}'
    EXPECT_EQ(e.message().rfind("invalid JSON: syntax error while parsing value", 0), 0u)
        << e.message();
    EXPECT_EQ(std::string(e.what()).rfind("t.json:3:16: invalid JSON: ", 0), 0u) << e.what();
  }
}

TEST(ProfileErrors, SyntaxErrorOnTheFirstLineAndAtTheEnd) {
  try {
    parse_profile("{,}", "t.json");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.column(), 2);
  }
  try {
    parse_profile("{\"name\": \"x\"\n", "t.json");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2);  // unexpected end of input, after the last newline
    EXPECT_EQ(e.column(), 1);
  }
  EXPECT_THROW(parse_profile("", "t.json"), ParseError);
}

TEST(ProfileErrors, TopLevelMustBeAnObject) {
  EXPECT_EQ(error_of("[1, 2]"),
            "t.json: expected a JSON object {...} at the top level, found [1,2]");
}

TEST(ProfileErrors, UnknownKeysAreRejectedWithAHint) {
  EXPECT_EQ(error_of(R"({"contcts": []})"),
            "t.json: unknown key \"contcts\" (did you mean \"contacts\"?)");
  EXPECT_EQ(error_of(R"({"unitscale": 1})"),
            "t.json: unknown key \"unitscale\" (did you mean \"unit_scale\"?)");
  EXPECT_EQ(error_of(R"({"facing": {"lefthip": "a"}})"),
            "t.json: unknown key \"facing.lefthip\" (did you mean \"left_hip\"?)");
  EXPECT_EQ(error_of(R"({"contacts": [{"bone": "a"}, {"bone": "b", "hight": 0.1}]})"),
            "t.json: unknown key \"contacts[1].hight\" (did you mean \"height\"?)");
}

TEST(ProfileErrors, UnknownKeysWithoutAHintListTheKnownOnes) {
  EXPECT_EQ(error_of(R"({"skeleton": 1})"),
            "t.json: unknown key \"skeleton\" (known keys: name, root_bone, facing, contacts, "
            "mirror_pairs, mirror_axis, unit_scale, frame_rate)");
}

TEST(ProfileErrors, DuplicateKeysAreRejected) {
  EXPECT_EQ(error_of(R"({"unit_scale": 1, "unit_scale": 0.01})"),
            "t.json: duplicate key \"unit_scale\"");
  EXPECT_EQ(error_of(R"({"contacts": [{"bone": "a"}, {"bone": "b", "bone": "c"}]})"),
            "t.json: duplicate key \"contacts[1].bone\"");
  EXPECT_EQ(error_of(R"({"facing": {"neck": "a", "neck": "b"}})"),
            "t.json: duplicate key \"facing.neck\"");
}

TEST(ProfileErrors, WrongTypesNameTheKeyAndWhatWasExpected) {
  EXPECT_EQ(error_of(R"({"name": 3})"), "t.json: \"name\": expected a string, found 3");
  EXPECT_EQ(error_of(R"({"root_bone": ""})"),
            "t.json: \"root_bone\": expected a joint name, found \"\"");
  EXPECT_EQ(error_of(R"({"root_bone": null})"),
            "t.json: \"root_bone\": expected a joint name, found null");
  EXPECT_EQ(error_of(R"({"facing": "hips"})"),
            "t.json: \"facing\": expected an object, found \"hips\"");
  EXPECT_EQ(error_of(R"({"facing": {"method": "neck"}})"),
            "t.json: \"facing.method\": expected \"hips_and_shoulders\" or \"neck_hips\", found "
            "\"neck\"");
  EXPECT_EQ(error_of(R"({"facing": {"left_shoulder": ["a"]}})"),
            "t.json: \"facing.left_shoulder\": expected a joint name, found [\"a\"]");
  EXPECT_EQ(error_of(R"({"contacts": {"bone": "a"}})"),
            "t.json: \"contacts\": expected an array of contact objects, found {\"bone\":\"a\"}");
  EXPECT_EQ(error_of(R"({"contacts": ["LeftFoot"]})"),
            "t.json: \"contacts[0]\": expected an object such as {\"bone\": \"LeftFoot\"}, found "
            "\"LeftFoot\"");
  EXPECT_EQ(error_of(R"({"contacts": [{"height": 0.1}]})"),
            "t.json: \"contacts[0]\": missing key \"bone\"");
  EXPECT_EQ(error_of(R"({"contacts": [{"bone": "a", "end_site": 1}]})"),
            "t.json: \"contacts[0].end_site\": expected true or false, found 1");
  EXPECT_EQ(error_of(R"({"mirror_pairs": [["a", "b"], ["c"]]})"),
            "t.json: \"mirror_pairs[1]\": expected a pair of joint names [left, right], found "
            "[\"c\"]");
  EXPECT_EQ(error_of(R"({"mirror_pairs": [["a", 5]]})"),
            "t.json: \"mirror_pairs[0][1]\": expected a joint name, found 5");
  EXPECT_EQ(error_of(R"({"mirror_pairs": "a"})"),
            "t.json: \"mirror_pairs\": expected an array of [left, right] pairs, found \"a\"");
  EXPECT_EQ(error_of(R"({"mirror_axis": "y"})"),
            "t.json: \"mirror_axis\": expected \"x\" or \"z\" (the normal of a vertical mirror "
            "plane), found \"y\"");
  EXPECT_EQ(error_of(R"({"mirror_axis": 0})"),
            "t.json: \"mirror_axis\": expected \"x\" or \"z\" (the normal of a vertical mirror "
            "plane), found 0");
}

TEST(ProfileErrors, NumbersAreTypeAndRangeChecked) {
  // The example from the design: a contact's height given as text.
  EXPECT_EQ(
      error_of(R"({"contacts": [{"bone": "a"}, {"bone": "b"}, {"bone": "c", "height": "abc"}]})"),
      "t.json: \"contacts[2].height\": expected a number >= 0, found \"abc\"");
  EXPECT_EQ(error_of(R"({"contacts": [{"bone": "a", "height": -0.1}]})"),
            "t.json: \"contacts[0].height\": expected a number >= 0, found -0.1");
  EXPECT_EQ(error_of(R"({"contacts": [{"bone": "a", "velocity": 0}]})"),
            "t.json: \"contacts[0].velocity\": expected a positive number, found 0");
  EXPECT_EQ(error_of(R"({"unit_scale": "cm"})"),
            "t.json: \"unit_scale\": expected a positive number, found \"cm\"");
  EXPECT_EQ(error_of(R"({"frame_rate": -30})"),
            "t.json: \"frame_rate\": expected a positive number, found -30");
  EXPECT_EQ(error_of(R"({"frame_rate": true})"),
            "t.json: \"frame_rate\": expected a positive number, found true");
  // Zero height is allowed: contact only when touching.
  EXPECT_EQ(parse_profile(R"({"contacts": [{"bone": "a", "height": 0}]})", "t.json")
                .contacts[0]
                .height_threshold,
            0.0);
}

TEST(ProfileErrors, LongValuesAreShortenedInMessages) {
  const std::string long_name(100, 'x');
  const std::string message = error_of("{\"unit_scale\": \"" + long_name + "\"}");
  EXPECT_EQ(message, "t.json: \"unit_scale\": expected a positive number, found \"" +
                         std::string(36, 'x') + "...");
}

TEST(ProfileErrors, ErrorsLeaveNoPartialResult) {
  // parse_profile either returns a whole profile or throws: a bad later key fails the whole file.
  EXPECT_THROW(parse_profile(R"({"name": "ok", "frame_rate": "x"})", "t.json"), Error);
}

// ---------------------------------------------------------------------------------------------
// validate_profile

TEST(ProfileValidate, AcceptsAMatchingProfile) {
  EXPECT_EQ(validate_profile(lafan_like_profile(), lafan_like_skeleton()), "");
  SkeletonProfile dog = dog_like_profile();
  dog.root_bone = "Hips";
  EXPECT_EQ(validate_profile(dog, lafan_like_skeleton()), "");
}

TEST(ProfileValidate, NamesTheFieldAndTheMissingBone) {
  const Skeleton skeleton = lafan_like_skeleton();
  SkeletonProfile p = lafan_like_profile();
  p.root_bone = "Hip";
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"root_bone\": no joint named \"Hip\" in the skeleton (did you mean \"Hips\"?)");
  p.root_bone = "";
  EXPECT_EQ(validate_profile(p, skeleton), "\"root_bone\": empty; expected a joint name");
  p = lafan_like_profile();
  p.right_shoulder = "Pelvis";
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"facing.right_shoulder\": no joint named \"Pelvis\" in the skeleton");
  p = lafan_like_profile();
  p.contacts[4].bone = "RightFot";
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"contacts[4].bone\": no joint named \"RightFot\" in the skeleton (did you mean "
            "\"RightFoot\"?)");
  p = lafan_like_profile();
  p.mirror_pairs[1].second = "RightToe";
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"mirror_pairs[1][1]\": no joint named \"RightToe\" in the skeleton");
}

TEST(ProfileValidate, FacingBonesMustDiffer) {
  const Skeleton skeleton = lafan_like_skeleton();
  SkeletonProfile p = lafan_like_profile();
  p.right_hip = p.left_hip;
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"facing.right_hip\": must differ from \"facing.left_hip\" (LeftUpLeg)");
  p = lafan_like_profile();
  p.right_shoulder = p.left_shoulder;
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"facing.right_shoulder\": must differ from \"facing.left_shoulder\" (LeftArm)");
  p = dog_like_profile();
  p.neck = "Hips";
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"facing.neck\": must differ from \"root_bone\" (Hips)");
  p.neck = "";
  EXPECT_EQ(validate_profile(p, skeleton), "\"facing.neck\": empty; expected a joint name");
}

TEST(ProfileValidate, ChecksOnlyTheFacingBonesOfTheChosenMethod) {
  SkeletonProfile p = dog_like_profile();
  p.left_hip = "NotThere";  // irrelevant for neck_hips
  EXPECT_EQ(validate_profile(p, lafan_like_skeleton()), "");
}

TEST(ProfileValidate, Contacts) {
  const Skeleton skeleton = lafan_like_skeleton();
  SkeletonProfile p = lafan_like_profile();
  p.contacts[0].end_site = true;  // Hips has no end site
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"contacts[0].end_site\": joint \"Hips\" has no end site");
  p = lafan_like_profile();
  p.contacts[1].height_threshold = -1.0;
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"contacts[1].height\": must be a number >= 0 (metres)");
  p = lafan_like_profile();
  p.contacts[1].velocity_threshold = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"contacts[1].velocity\": must be a positive number (metres per second)");
  p = lafan_like_profile();
  p.contacts.push_back(p.contacts[3]);
  EXPECT_EQ(validate_profile(p, skeleton), "\"contacts[5]\": repeats contacts[3] (LeftFoot)");
  p.contacts.back().end_site = true;  // the foot joint and its end site are different sensors
  EXPECT_EQ(validate_profile(p, skeleton), "");
  p.contacts.clear();  // no contacts at all is allowed
  EXPECT_EQ(validate_profile(p, skeleton), "");
}

TEST(ProfileValidate, MirrorPairs) {
  const Skeleton skeleton = lafan_like_skeleton();
  SkeletonProfile p = lafan_like_profile();
  p.mirror_pairs.push_back({"LeftFoot", "LeftHand"});
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"mirror_pairs\": joint \"LeftFoot\" appears in more than one mirror pair");
  p = lafan_like_profile();
  p.mirror_pairs.push_back({"Spine", "Spine"});
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"mirror_pairs\": joint \"Spine\" is paired with itself");
}

TEST(ProfileValidate, Ranges) {
  const Skeleton skeleton = lafan_like_skeleton();
  SkeletonProfile p = lafan_like_profile();
  p.mirror_axis = 1;
  EXPECT_EQ(
      validate_profile(p, skeleton),
      "\"mirror_axis\": must be 0 (x) or 2 (z): the mirror plane must be vertical and Y is up");
  p = lafan_like_profile();
  p.unit_scale = 0.0;
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"unit_scale\": must be a positive number (metres per file unit)");
  p = lafan_like_profile();
  p.frame_rate = std::numeric_limits<double>::infinity();
  EXPECT_EQ(validate_profile(p, skeleton),
            "\"frame_rate\": must be a positive number (frames per second)");
}

// ---------------------------------------------------------------------------------------------
// derive_profile on committed fixtures

TEST(ProfileDerive, DazNamedBiped) {
  // DAZ/Poser names: "hip", lowercase l/r prefixes, "lShldr" is the upper arm, "lCollar" the
  // clavicle.
  const SkeletonProfile p =
      derive_profile(read_bvh(test::fixture_path("bvh/profile_daz_biped.bvh")));
  SkeletonProfile expected;
  expected.root_bone = "hip";
  expected.facing = FacingMethod::kHipsAndShoulders;
  expected.left_hip = "lThigh";
  expected.right_hip = "rThigh";
  expected.left_shoulder = "lShldr";
  expected.right_shoulder = "rShldr";
  expected.contacts = {{"hip", false, 0.15, 1.0},
                       {"lHand", false, 0.15, 1.0},
                       {"rHand", false, 0.15, 1.0},
                       {"lFoot", false, 0.15, 1.0},
                       {"rFoot", false, 0.15, 1.0}};
  expected.mirror_pairs = {{"lCollar", "rCollar"}, {"lShldr", "rShldr"}, {"lForeArm", "rForeArm"},
                           {"lHand", "rHand"},     {"lThigh", "rThigh"}, {"lShin", "rShin"},
                           {"lFoot", "rFoot"},     {"lToe", "rToe"}};
  expected.mirror_axis = 0;
  expected.unit_scale = 0.01;
  expected.frame_rate = 30.0;
  expect_same_profile(p, expected);
}

TEST(ProfileDerive, LyingBipedStaysABiped) {
  // Unreal-style words with L_/R_ prefixes, twist bones on the thighs and upper arms and fingers
  // on the hands (limb chains must follow the longest branch), and the body lying face down: the
  // limb proportions, not the pose, decide the body plan.
  const Clip clip = read_bvh(test::fixture_path("bvh/profile_crawl_biped.bvh"));
  const SkeletonProfile p = derive_profile(clip);
  EXPECT_EQ(p.root_bone, "pelvis");
  EXPECT_EQ(p.facing, FacingMethod::kHipsAndShoulders);
  EXPECT_EQ(p.left_hip, "L_thigh");
  EXPECT_EQ(p.right_hip, "R_thigh");
  EXPECT_EQ(p.left_shoulder, "L_upperarm");
  EXPECT_EQ(p.right_shoulder, "R_upperarm");
  ASSERT_EQ(p.contacts.size(), 5u);
  EXPECT_EQ(p.contacts[0].bone, "pelvis");
  EXPECT_EQ(p.contacts[1].bone, "L_hand");
  EXPECT_EQ(p.contacts[2].bone, "R_hand");
  EXPECT_EQ(p.contacts[3].bone, "L_foot");
  EXPECT_EQ(p.contacts[4].bone, "R_foot");
  EXPECT_EQ(validate_profile(p, clip.skeleton), "");
}

TEST(ProfileDerive, QuadrupedWithoutAnatomicalNames) {
  // Metres, "_L/_R" suffixes, a root not named like hips (found as the joint with >= 3 children),
  // limbs named front0..3 / hind1..3 (upper and lower joints found from segment lengths), and a
  // neck named "cervical" (found as the centre child of the front-limb attachment).
  const Clip clip = read_bvh(test::fixture_path("bvh/profile_quadruped.bvh"));
  SkeletonProfile expected;
  expected.root_bone = "root";
  expected.facing = FacingMethod::kNeckHips;
  expected.neck = "cervical";
  const double h = 1.0 / 30.0;
  expected.contacts = {{"front3_L", true, h, 1.0},
                       {"front3_R", true, h, 1.0},
                       {"hind3_L", true, h, 1.0},
                       {"hind3_R", true, h, 1.0}};
  expected.mirror_pairs = {{"front0_L", "front0_R"}, {"front1_L", "front1_R"},
                           {"front2_L", "front2_R"}, {"front3_L", "front3_R"},
                           {"hind1_L", "hind1_R"},   {"hind2_L", "hind2_R"},
                           {"hind3_L", "hind3_R"}};
  expected.unit_scale = 1.0;
  expected.frame_rate = 60.0;
  const SkeletonProfile p = derive_profile(clip);
  expect_same_profile(p, expected);
  EXPECT_EQ(validate_profile(p, clip.skeleton), "");
}

TEST(ProfileDerive, WorksWithoutFrames) {
  Clip clip = read_bvh(test::fixture_path("bvh/profile_daz_biped.bvh"));
  clip.frames.clear();
  const SkeletonProfile p = derive_profile(clip);
  EXPECT_EQ(p.root_bone, "hip");
  EXPECT_EQ(p.unit_scale, 0.01);  // from the rest pose
}

TEST(ProfileDerive, RoundsTheFrameRate) {
  Clip clip = read_bvh(test::fixture_path("bvh/profile_daz_biped.bvh"));
  clip.frame_time = 0.0416667;
  EXPECT_EQ(derive_profile(clip).frame_rate, 24.0);
}

TEST(ProfileDerive, OverrideAppliesOnTopOfTheDerivedProfile) {
  const Clip clip = read_bvh(test::fixture_path("bvh/profile_daz_biped.bvh"));
  const SkeletonProfile p =
      read_profile(test::fixture_path("bvh/profile_override.json"), derive_profile(clip));
  ASSERT_EQ(p.contacts.size(), 2u);
  EXPECT_EQ(p.contacts[0].bone, "lFoot");
  EXPECT_EQ(p.contacts[0].height_threshold, 0.1);
  EXPECT_EQ(p.contacts[0].velocity_threshold, 1.0);  // inherited from the derived contact
  EXPECT_EQ(p.root_bone, "hip");
  EXPECT_EQ(validate_profile(p, clip.skeleton), "");
}

TEST(ProfileDerive, ExplainsWhatIsMissing) {
  // Joint names with no left/right convention: no limbs can be paired.
  Clip clip = read_bvh(test::fixture_path("bvh/profile_daz_biped.bvh"));
  std::vector<Joint> joints = clip.skeleton.joints();
  for (size_t i = 0; i < joints.size(); ++i)
    joints[i].name = std::string("j").append(std::to_string(i));
  clip.skeleton = Skeleton(joints);
  try {
    derive_profile(clip);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot derive a skeleton profile: found 0 limb pair(s), need two (legs and arms); a "
              "limb pair is two chains of three or more joints hanging from one centre joint, "
              "paired by joint names (Left*/Right*, *_L/*_R, *.L/*.R, L_*/R_*, lName/rName; 0 "
              "mirror pair(s) found): set \"facing\" and \"contacts\". Write a profile file "
              "(profiles/*.json are complete examples) and pass it with --profile");
  }
}

TEST(ProfileDerive, ReportsEveryProblemAtOnce) {
  // A chain with no branches (no hips), no pairs, and a size that fits no length unit.
  std::vector<Joint> joints(3);
  for (int i = 0; i < 3; ++i) {
    joints[i].name = std::string("bone").append(std::to_string(i));
    joints[i].parent = i - 1;
    joints[i].offset = Vec3(0, i == 0 ? 0.0 : 1e6, 0);
  }
  Clip clip;
  clip.skeleton = Skeleton(joints);
  try {
    derive_profile(clip);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("no hips joint"), std::string::npos) << message;
    EXPECT_NE(message.find("set \"root_bone\""), std::string::npos) << message;
    EXPECT_NE(message.find("found 0 limb pair(s)"), std::string::npos) << message;
    EXPECT_NE(message.find("set \"unit_scale\""), std::string::npos) << message;
  }
}

TEST(ProfileDerive, RejectsAnInvalidClip) {
  Clip clip;  // no joints
  try {
    derive_profile(clip);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot derive a skeleton profile: ", 0), 0u) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Shipped profiles and the data-root skeletons

// (shipped profile name, a data-root clip of that skeleton)
class ShippedProfile : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

TEST_P(ShippedProfile, IsInCanonicalFormat) {
  const std::string path = shipped_profile_path(GetParam().first);
  EXPECT_EQ(format_profile(read_profile(path)), read_file(path)) << path;
}

TEST_P(ShippedProfile, EqualsTheDerivedProfile) {
  MIB_REQUIRE_DATA(GetParam().second);
  const Clip clip = read_bvh(test::data_path(GetParam().second));
  const SkeletonProfile shipped = read_profile(shipped_profile_path(GetParam().first));
  EXPECT_EQ(validate_profile(shipped, clip.skeleton), "");
  SkeletonProfile derived = derive_profile(clip);
  derived.name = shipped.name;  // a derived profile has no name of its own
  expect_same_profile(derived, shipped);
}

INSTANTIATE_TEST_SUITE_P(
    Profiles, ShippedProfile,
    ::testing::Values(std::pair{"bandai-namco",
                                "bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh"},
                      std::pair{"lafan1", "lafan1/full/walk4_subject1.bvh"},
                      std::pair{"mann-dog", "mann-dog/D1_001_KAN01_001.bvh"}),
    [](const auto& param_info) {
      std::string name = param_info.param.first;
      std::replace(name.begin(), name.end(), '-', '_');
      return name;
    });

}  // namespace
}  // namespace mib
