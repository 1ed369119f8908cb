// The authoring tool's JSON API on the shipped default model and the example clips, without HTTP:
// every route's answer, the validation of every field (400 with a message naming it), path
// safety, limits, that generate and export give what `mib generate` gives, and concurrent use.
#include "mib/server/authoring_api.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "mib/authoring/keys_generation.h"
#include "mib/offline/bvh.h"
#include "mib/offline/keys_file.h"
#include "shipped_model.h"

namespace mib {
namespace {

using nlohmann::json;

const std::string kSource = MIB_SOURCE_DIR;
const std::string kExamples = kSource + "/examples";

using test::default_model;

// A walk into a run 60 frames later, placed 3 m ahead of the start.
const char* kTwoKeys = R"({
  "start": {"clip": "walk_normal.bvh", "frame": 45},
  "keys": [{"clip": "run_normal.bvh", "frame": 30, "time": 2.0,
            "place": {"position": [0, 3], "facing": 0, "relative": true}}]
})";

class AuthoringApiTest : public testing::Test {
 protected:
  explicit AuthoringApiTest(ApiLimits limits = {})
      : api_(default_model(), "bandai-namco.mib", ClipRoots({kExamples}), limits) {}

  ApiResponse get(const std::string& path,
                  std::vector<std::pair<std::string, std::string>> query = {}) {
    ApiRequest request;
    request.method = "GET";
    request.path = path;
    request.query = std::move(query);
    return api_.handle(request);
  }
  ApiResponse post(const std::string& path, const std::string& body,
                   std::vector<std::pair<std::string, std::string>> query = {}) {
    ApiRequest request;
    request.method = "POST";
    request.path = path;
    request.query = std::move(query);
    request.body = body;
    return api_.handle(request);
  }
  // The error of a 400 (or other) answer, checking that it is one.
  static std::string error(const ApiResponse& response, int status = 400) {
    EXPECT_EQ(response.status, status) << response.body;
    EXPECT_EQ(response.content_type, "application/json");
    const json body = json::parse(response.body);
    return body.at("error").get<std::string>();
  }

  AuthoringApi api_;
};

TEST_F(AuthoringApiTest, InfoNamesTheModelItsStylesAndTheFolders) {
  const ApiResponse response = get("/api/info");
  ASSERT_EQ(response.status, 200);
  const json info = json::parse(response.body);
  EXPECT_EQ(info["model"]["name"], "bandai-namco.mib");
  EXPECT_EQ(info["model"]["fps"], 30.0);
  EXPECT_EQ(info["model"]["styles"].size(), default_model().style_labels.size());
  EXPECT_EQ(info["data_folders"], json::array({kExamples}));
  EXPECT_EQ(info["context_frames"], 10);
  EXPECT_EQ(error(get("/api/info", {{"x", "1"}})),
            "unknown query parameter \"x\" (this route takes none)");
}

TEST_F(AuthoringApiTest, ListsTheExampleClips) {
  const json clips = json::parse(get("/api/clips").body);
  ASSERT_EQ(clips["clips"].size(), 3u);
  EXPECT_EQ(clips["clips"][0]["clip"], "run_normal.bvh");
  EXPECT_EQ(clips["clips"][1]["clip"], "walk_elderly.bvh");
  EXPECT_EQ(clips["clips"][2]["clip"], "walk_normal.bvh");
  EXPECT_FALSE(clips["truncated"].get<bool>());
}

TEST_F(AuthoringApiTest, SendsAClipsMotionAndRoots) {
  for (const char* mirror : {"false", "true"}) {
    const ApiResponse response =
        get("/api/clip", {{"clip", "walk_normal.bvh"}, {"mirror", mirror}});
    ASSERT_EQ(response.status, 200) << response.body;
    const json clip = json::parse(response.body);
    EXPECT_EQ(clip["file_frames"], 60);
    EXPECT_EQ(clip["frames"], 60);
    EXPECT_EQ(clip["roots"].size(), 60u);
    EXPECT_EQ(clip["roots"][0].size(), 3u);
    EXPECT_EQ(clip["mirror"], std::string(mirror) == "true");
    const json& motion = clip["motion"];
    EXPECT_EQ(motion["frames"], 60);
    EXPECT_EQ(motion["positions"].size(), 60 * motion["names"].size() * 3);
  }
}

TEST_F(AuthoringApiTest, RefusesBadClipRequests) {
  EXPECT_EQ(error(get("/api/clip")), "missing query parameter \"clip\"");
  EXPECT_EQ(error(get("/api/clip", {{"clip", "walk_normal.bvh"}, {"mirror", "yes"}})),
            "query parameter \"mirror\": expected true or false, got \"yes\"");
  EXPECT_EQ(error(get("/api/clip", {{"clip", "walk_normal.bvh"}, {"frame", "1"}})),
            "unknown query parameter \"frame\" (expected clip, mirror)");
  EXPECT_EQ(error(get("/api/clip", {{"clip", "../tests/data/bvh/convert_small.bvh"}})),
            "query parameter \"clip\": \"../tests/data/bvh/convert_small.bvh\" contains \"..\" "
            "(clip names stay inside the data folders)");
  EXPECT_NE(error(get("/api/clip", {{"clip", kExamples + "/walk_normal.bvh"}})).find("absolute"),
            std::string::npos);
  EXPECT_NE(error(get("/api/clip", {{"clip", "keys.json"}})).find("not a .bvh file"),
            std::string::npos);
  EXPECT_NE(error(get("/api/clip", {{"clip", "nothere.bvh"}})).find("no clip \"nothere.bvh\""),
            std::string::npos);
}

TEST_F(AuthoringApiTest, AnswersUnknownRoutesAndWrongMethods) {
  EXPECT_EQ(error(get("/api/nope"), 404),
            "no API route /api/nope (docs/authoring_tool.md lists them)");
  EXPECT_EQ(error(get("/api/generate"), 405), "/api/generate takes POST, not GET");
  EXPECT_EQ(error(post("/api/info", "{}"), 405), "/api/info takes GET, not POST");
}

TEST_F(AuthoringApiTest, GeneratesTheMotionWithContactsAndKeys) {
  const ApiResponse response = post("/api/generate", kTwoKeys);
  ASSERT_EQ(response.status, 200) << response.body;
  const json out = json::parse(response.body);
  EXPECT_EQ(out["frames"], 10 + 60 + 1);
  EXPECT_EQ(out["context_frames"], 10);
  EXPECT_EQ(out["key_frames"], json::array({70}));
  EXPECT_EQ(out["generated_steps"], 60);
  EXPECT_EQ(out["reach"].size(), 1u);
  EXPECT_EQ(out["contacts"].size(), 71u);
  EXPECT_TRUE(out["contacts"][0].empty());  // context frames have no predictions
  EXPECT_EQ(out["contacts"][20].size(), default_model().profile.contacts.size());
  EXPECT_EQ(out["contact_points"].size(), default_model().profile.contacts.size());
  for (const json& c : out["contact_points"]) EXPECT_GE(c["point"].get<int>(), 0);
  EXPECT_EQ(out["motion"]["frames"], 71);
  EXPECT_EQ(out["motion"]["context"], 10);
  EXPECT_EQ(out["motion"]["keys"][0]["label"], "key 1: run_normal.bvh:30");
  EXPECT_GT(out["ms"]["in_betweening"].get<double>(), 0.0);
}

// The tool gives exactly what generate_from_keys (and so `mib generate --keys`) gives.
TEST_F(AuthoringApiTest, ExportsWhatMibGenerateWrites) {
  const ApiResponse bvh = post("/api/export", kTwoKeys, {{"format", "bvh"}, {"name", "walk"}});
  ASSERT_EQ(bvh.status, 200) << bvh.body;
  EXPECT_EQ(bvh.filename, "walk.bvh");
  KeysFile plan = parse_keys_file(kTwoKeys, kExamples + "/keys.json");
  ClipFrameCache cache(default_model());
  const KeysGeneration direct =
      generate_from_keys(default_model(), plan, KeysGenerationOptions(), &cache);
  EXPECT_EQ(bvh.body, format_bvh(direct.clip));
  EXPECT_EQ(parse_bvh(bvh.body, "export").num_frames(), 71);

  const ApiResponse glb = post("/api/export", kTwoKeys, {{"format", "glb"}});
  ASSERT_EQ(glb.status, 200) << glb.body;
  EXPECT_EQ(glb.filename, "composition.glb");
  EXPECT_EQ(glb.content_type, "model/gltf-binary");
  EXPECT_EQ(glb.body.substr(0, 4), "glTF");

  EXPECT_EQ(error(post("/api/export", kTwoKeys)), "missing query parameter \"format\"");
  EXPECT_EQ(error(post("/api/export", kTwoKeys, {{"format", "fbx"}})),
            "query parameter \"format\": expected \"bvh\" or \"glb\", got \"fbx\"");
}

TEST_F(AuthoringApiTest, RefusesBadCompositionsNamingTheField) {
  EXPECT_NE(error(post("/api/generate", "")).find("composition:1:1"), std::string::npos);
  EXPECT_NE(error(post("/api/generate", "{\"start\": ")).find("composition:1:"), std::string::npos);
  EXPECT_NE(error(post("/api/generate", "[1, 2]")).find("expected an object"), std::string::npos);
  const std::string unknown = error(post("/api/generate", R"({"start": {"clip": "walk_normal.bvh",
      "frame": 1}, "keys": [{"clip": "run_normal.bvh", "frame": 1, "time": 1, "tme": 1}]})"));
  EXPECT_NE(unknown.find("unknown key \"tme\""), std::string::npos) << unknown;
  EXPECT_NE(error(post("/api/generate", R"({"start": {"clip": "../models/x.bvh", "frame": 1},
      "keys": [{"clip": "run_normal.bvh", "frame": 1, "time": 1}]})"))
                .find("composition: start.clip: \"../models/x.bvh\" contains \"..\""),
            std::string::npos);
  EXPECT_NE(error(post("/api/generate", R"({"start": {"clip": "walk_normal.bvh", "frame": 1},
      "keys": [{"clip": "/etc/passwd", "frame": 1, "time": 1}]})"))
                .find("composition: keys[0].clip: \"/etc/passwd\" is an absolute path"),
            std::string::npos);
  EXPECT_NE(error(post("/api/generate", R"({"start": {"clip": "walk_normal.bvh", "frame": 1},
      "keys": [{"clip": "run_normal.bvh", "frame": 600, "time": 1}]})"))
                .find("frame 600 is out of range (the clip has frames 0..59)"),
            std::string::npos);
  EXPECT_NE(error(post("/api/generate", R"({"start": {"clip": "walk_normal.bvh", "frame": 1},
      "keys": [{"clip": "run_normal.bvh", "frame": 1, "time": 1, "style": "sleepy"}]})"))
                .find("unknown style \"sleepy\""),
            std::string::npos);
  EXPECT_NE(error(post("/api/generate", R"({"start": {"clip": "walk_normal.bvh", "frame": 1},
      "keys": [{"clip": "run_normal.bvh", "frame": 1, "time": 1000}]})"))
                .find("keys[0].time: 1000 s is beyond the server's limit of 120 s"),
            std::string::npos);
  EXPECT_NE(error(post("/api/generate", kTwoKeys, {{"name", "../x.json"}}))
                .find("expected a plain file name"),
            std::string::npos);
  EXPECT_NE(error(post("/api/generate", kTwoKeys, {{"name", "mine.json"}, {"x", "1"}}))
                .find("unknown query parameter \"x\" (expected name)"),
            std::string::npos);
}

TEST_F(AuthoringApiTest, ChecksKeysFilesAndNormalisesClipNames) {
  const std::string text = R"({"start": {"clip": "./walk_normal.bvh", "frame": 45},
      "keys": [{"clip": "sub/../run_normal.bvh", "frame": 30, "time": 1.5}],
      "trajectory_control": 0.5})";
  const ApiResponse response = post("/api/keys", text, {{"name", "mine.json"}});
  ASSERT_EQ(response.status, 200) << response.body;
  const json doc = json::parse(response.body)["keys_file"];
  EXPECT_EQ(doc["start"]["clip"], "walk_normal.bvh");
  EXPECT_EQ(doc["keys"][0]["clip"], "run_normal.bvh");
  EXPECT_EQ(doc["trajectory_control"], 0.5);

  const std::string syntax = error(post("/api/keys", "{\n  \"start\": }", {{"name", "mine.json"}}));
  EXPECT_EQ(syntax.rfind("mine.json:2:", 0), 0u) << syntax;
  EXPECT_NE(error(post("/api/keys", R"({"start": {"clip": "missing.bvh", "frame": 0},
      "keys": [{"clip": "run_normal.bvh", "frame": 1, "time": 1}]})"))
                .find("keys.json: start.clip: no clip \"missing.bvh\""),
            std::string::npos);
}

TEST_F(AuthoringApiTest, ServesConcurrentClients) {
  const std::string expected = post("/api/export", kTwoKeys, {{"format", "bvh"}}).body;
  std::vector<std::thread> threads;
  std::vector<int> ok(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 3; ++i) {
        const ApiResponse clip =
            get("/api/clip", {{"clip", i % 2 ? "run_normal.bvh" : "walk_normal.bvh"}});
        const ApiResponse bvh = post("/api/export", kTwoKeys, {{"format", "bvh"}});
        if (clip.status == 200 && bvh.status == 200 && bvh.body == expected) ++ok[t];
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(ok, std::vector<int>(4, 3));
}

class SmallLimitsTest : public AuthoringApiTest {
 protected:
  static ApiLimits limits() {
    ApiLimits l;
    l.max_body_bytes = 400;
    l.max_keys = 1;
    l.max_cached_clips = 1;
    return l;
  }
  SmallLimitsTest() : AuthoringApiTest(limits()) {}
};

TEST_F(SmallLimitsTest, RefusesBigBodiesAndTooManyKeysAndEvictsClips) {
  EXPECT_EQ(error(post("/api/generate", std::string(401, ' ')), 413),
            "the request body is larger than 400 bytes");
  EXPECT_NE(error(post("/api/generate", R"({"start": {"clip": "walk_normal.bvh", "frame": 1},
      "keys": [{"clip": "run_normal.bvh", "frame": 1, "time": 1},
               {"clip": "run_normal.bvh", "frame": 2, "time": 2}]})"))
                .find("keys: 2 keys, more than the server's limit of 1"),
            std::string::npos);
  // One clip in memory at a time: each request reads its clip again, and still answers.
  for (const char* clip : {"walk_normal.bvh", "run_normal.bvh", "walk_normal.bvh"}) {
    EXPECT_EQ(get("/api/clip", {{"clip", clip}}).status, 200) << clip;
  }
  EXPECT_EQ(post("/api/generate", kTwoKeys).status, 200);
}

}  // namespace
}  // namespace mib
