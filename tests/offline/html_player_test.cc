// HTML player pages: the data read back from the page, the inlined three.js and player, escaping
// against markup in titles and labels, rejected input, and the atomic write.
#include "mib/offline/html_player.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "test_support.h"

namespace mib {
namespace {

// Three joints in a chain, the last with an end site 0.1 m further up; frames move along X.
HtmlAnimation small_animation(int num_frames = 4) {
  std::vector<Joint> joints(3);
  joints[0].name = "Hips";
  joints[1].name = "Spine";
  joints[1].parent = 0;
  joints[1].offset = Vec3(0, 0.3, 0);
  joints[2].name = "Head";
  joints[2].parent = 1;
  joints[2].offset = Vec3(0, 0.4, 0);
  joints[2].end_site = Vec3(0, 0.1, 0);
  HtmlAnimation animation;
  animation.title = "small";
  animation.skeleton = Skeleton(joints);
  animation.fps = 30.0;
  for (int f = 0; f < num_frames; ++f) {
    GlobalPose pose;
    const double x = 0.0126 * f;
    pose.positions = {Vec3(x, 1.0, 0), Vec3(x, 1.3, 0), Vec3(x, 1.7, 0)};
    pose.rotations.assign(3, Quat::Identity());
    animation.frames.push_back(pose);
  }
  animation.key_frames = {1, 3};
  animation.key_labels = {"key 1: a.bvh:10", "key 2: b.bvh:20"};
  animation.context_frames = 1;
  return animation;
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The JSON in the page's data element.
nlohmann::json page_data(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"mib-data\">";
  const size_t begin = page.find(open);
  EXPECT_NE(begin, std::string::npos);
  const size_t end = page.find("</script>", begin);
  return nlohmann::json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

std::string page_error(const HtmlAnimation& animation) {
  try {
    html_player_page(animation);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(HtmlPlayer, PageHoldsTheData) {
  const nlohmann::json data = page_data(html_player_page(small_animation()));
  EXPECT_EQ(data["title"], "small");
  EXPECT_EQ(data["fps"], 30.0);
  EXPECT_EQ(data["frames"], 4);
  EXPECT_EQ(data["context"], 1);
  // The end site comes after the joints, as a point whose parent is its joint.
  EXPECT_EQ(data["names"], nlohmann::json({"Hips", "Spine", "Head", "Head (end)"}));
  EXPECT_EQ(data["parents"], nlohmann::json({-1, 0, 1, 2}));
  ASSERT_EQ(data["keys"].size(), 2u);
  EXPECT_EQ(data["keys"][1]["frame"], 3);
  EXPECT_EQ(data["keys"][1]["label"], "key 2: b.bvh:20");
  // Millimetres, rounded: frame 1 is at x = 12.6 mm; 4 frames x 4 points x 3 coordinates.
  const nlohmann::json& positions = data["positions"];
  ASSERT_EQ(positions.size(), 48u);
  EXPECT_EQ(positions[0], 0);
  EXPECT_EQ(positions[1], 1000);
  EXPECT_EQ(positions[9 + 1], 1800);  // the end site, 0.1 m above the head
  EXPECT_EQ(positions[12], 13);
  EXPECT_EQ(positions[36], 38);  // 37.8 mm
}

TEST(HtmlPlayer, EndSitesNeedRotations) {
  HtmlAnimation animation = small_animation();
  for (GlobalPose& pose : animation.frames) pose.rotations.clear();
  const nlohmann::json data = page_data(html_player_page(animation));
  EXPECT_EQ(data["names"].size(), 3u);
  EXPECT_EQ(data["positions"].size(), 36u);
}

TEST(HtmlPlayer, DefaultTitleAndLabels) {
  HtmlAnimation animation = small_animation();
  animation.title.clear();
  animation.key_labels.clear();
  const std::string page = html_player_page(animation);
  EXPECT_NE(page.find("<title>mib motion</title>"), std::string::npos);
  const nlohmann::json data = page_data(page);
  EXPECT_EQ(data["keys"][0]["label"], "key 1");
  EXPECT_EQ(data["keys"][1]["label"], "key 2");
}

TEST(HtmlPlayer, InlinesThreeAndThePlayer) {
  const std::string page = html_player_page(small_animation());
  EXPECT_EQ(page.rfind("<!doctype html>", 0), 0u);
  EXPECT_NE(page.find("var THREE="), std::string::npos);                // the three.js bundle
  EXPECT_NE(page.find("Three.js Authors"), std::string::npos);          // with its licence notice
  EXPECT_NE(page.find("window.mibPlayer = state"), std::string::npos);  // web/player/player.js
  EXPECT_NE(page.find("#timeline"), std::string::npos);                 // web/player/player.css
  EXPECT_EQ(page.find("@MIB_"), std::string::npos);                     // every placeholder filled
  // Nothing is loaded from anywhere: no src= or href= attributes, no module imports.
  EXPECT_EQ(page.find(" src="), std::string::npos);
  EXPECT_EQ(page.find(" href="), std::string::npos);
  // Exactly the page's own three script elements: the inlined code closes none early.
  EXPECT_EQ(count(page, "<script"), 3u);
  EXPECT_EQ(count(page, "</script"), 3u);
  EXPECT_EQ(count(page, "<!--"), 1u);  // the template's own comment, before any script
}

TEST(HtmlPlayer, EscapesMarkupInTitleAndLabels) {
  HtmlAnimation animation = small_animation();
  const std::string evil = "</script><script>alert(1)</script><!-- & \"x\"";
  animation.title = evil;
  animation.key_labels[0] = evil;
  animation.skeleton.mutable_joint(1).name = "</SCRIPT>";
  const std::string page = html_player_page(animation);
  EXPECT_EQ(count(page, "<script"), 3u);
  EXPECT_EQ(count(page, "</script"), 3u);
  EXPECT_EQ(page.find("</SCRIPT>"), std::string::npos);
  EXPECT_EQ(page.find("<!-- &"), std::string::npos);
  EXPECT_NE(page.find("<title>&lt;/script&gt;&lt;script&gt;alert(1)"), std::string::npos);
  // The data still reads back as the original text.
  const nlohmann::json data = page_data(page);
  EXPECT_EQ(data["title"], evil);
  EXPECT_EQ(data["keys"][0]["label"], evil);
  EXPECT_EQ(data["names"][1], "</SCRIPT>");
}

TEST(HtmlPlayer, RejectsBadInput) {
  HtmlAnimation animation = small_animation();
  animation.frames.clear();
  EXPECT_EQ(page_error(animation), "html player: no frames");

  animation = small_animation();
  animation.frames[2].positions.pop_back();
  EXPECT_EQ(page_error(animation),
            "html player: frame 2 has 2 joint positions, the skeleton has 3 joints");

  animation = small_animation();
  animation.frames[1].rotations.pop_back();
  EXPECT_EQ(page_error(animation),
            "html player: frame 1 has 2 joint rotations, the skeleton has 3 joints");

  animation = small_animation();
  animation.frames[3].positions[1].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(page_error(animation).find("frame 3, joint \"Spine\": position"), std::string::npos);

  animation = small_animation();
  animation.frames[0].positions[0].x() = 1e9;  // not metres
  EXPECT_NE(page_error(animation).find("is not a finite position in metres"), std::string::npos);

  animation = small_animation();
  animation.frames[0].rotations[2].w() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(page_error(animation), "html player: frame 0, joint \"Head\": rotation is not finite");

  animation = small_animation();
  animation.key_frames[1] = 4;
  EXPECT_EQ(page_error(animation), "html player: key 2 is at frame 4, outside the frames 0..3");
  animation.key_frames[1] = -1;
  EXPECT_EQ(page_error(animation), "html player: key 2 is at frame -1, outside the frames 0..3");

  animation = small_animation();
  animation.key_labels.pop_back();
  EXPECT_EQ(page_error(animation), "html player: 1 key labels for 2 key frames");

  animation = small_animation();
  animation.context_frames = 5;
  EXPECT_EQ(page_error(animation), "html player: 5 context frames for 4 frames");

  animation = small_animation();
  animation.fps = 0;
  EXPECT_EQ(page_error(animation), "html player: fps must be positive and finite, got 0");

  animation = small_animation();
  animation.skeleton = Skeleton();
  EXPECT_NE(page_error(animation).find("html player: bad skeleton: "), std::string::npos);
}

class HtmlPlayerFile : public test::ScratchDirTest {};

TEST_F(HtmlPlayerFile, WritesAndOverwrites) {
  const std::string path = (dir_ / "out.html").string();
  write_file_atomically(path, "old content");
  write_html_player(small_animation(), path);
  EXPECT_EQ(read_file(path), html_player_page(small_animation()));
  EXPECT_EQ(entries(), 1);  // no temporary file left behind
}

TEST_F(HtmlPlayerFile, FailsWithoutTouchingFiles) {
  const std::string path = (dir_ / "out.html").string();
  write_file_atomically(path, "kept");
  HtmlAnimation bad = small_animation();
  bad.key_frames[0] = 9;
  try {
    write_html_player(bad, path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": html player: key 1 is at frame 9, outside the frames 0..3");
  }
  EXPECT_EQ(read_file(path), "kept");

  // The target is a non-empty folder: the rename fails and leaves nothing behind.
  std::filesystem::create_directories(dir_ / "taken" / "inside");
  EXPECT_THROW(write_html_player(small_animation(), (dir_ / "taken").string()), Error);
  EXPECT_EQ(entries(), 2);
  EXPECT_TRUE(std::filesystem::is_directory(dir_ / "taken"));
}

}  // namespace
}  // namespace mib
