// generate_from_keys on the shipped default model and the example clips: what `mib generate
// --keys` and the authoring tool produce.
#include "mib/authoring/keys_generation.h"

#include <gtest/gtest.h>

#include <string>

#include "mib/authoring/style_names.h"
#include "mib/offline/error.h"

namespace mib {
namespace {

const std::string kSource = MIB_SOURCE_DIR;

const RuntimeModel& default_model() {
  static const RuntimeModel model = [] {
    RuntimeModel m;
    std::string error;
    if (!read_model(kSource + "/models/bandai-namco.mib", &m, &error)) ADD_FAILURE() << error;
    return m;
  }();
  return model;
}

KeysFile two_key_plan() {
  KeysFile plan;
  plan.start = {kSource + "/examples/walk_normal.bvh", 45, false};
  KeySpec run;
  run.pose = {kSource + "/examples/run_normal.bvh", 30, false};
  run.time_s = 1.0;
  run.place = Placement{0.0, 3.0, 0.0, true};
  KeySpec walk;
  walk.pose = {kSource + "/examples/walk_elderly.bvh", 30, true};
  walk.time_s = 2.0;
  walk.style = {{"elderly", 1.0}};
  plan.keys = {run, walk};
  return plan;
}

TEST(KeysGeneration, FramesContextAndKeysLineUp) {
  const RuntimeModel& model = default_model();
  ClipFrameCache clips(model);
  KeysGenerationOptions options;
  options.context = 10;
  const KeysGeneration out = generate_from_keys(model, two_key_plan(), options, &clips);
  ASSERT_EQ(out.context_frames, 10);
  ASSERT_EQ(out.key_frames.size(), 2u);
  EXPECT_EQ(out.key_frames[0], 10 + 30);
  EXPECT_EQ(out.key_frames[1], 10 + 60);
  EXPECT_EQ(out.clip.num_frames(), 10 + 60 + 1);
  EXPECT_EQ(out.generated_steps, 60);
  EXPECT_EQ(out.world_frames.size(), static_cast<size_t>(out.clip.num_frames()));
  EXPECT_EQ(out.contacts.size(), static_cast<size_t>(out.clip.num_frames()));
  EXPECT_TRUE(out.contacts.front().empty());
  EXPECT_EQ(out.contacts.back().size(), model.profile.contacts.size());
  EXPECT_EQ(out.key_labels[1], "key 2: walk_elderly.bvh:30:mirror");
  EXPECT_EQ(out.clip.skeleton.num_joints(), model.skeleton.num_joints());
  EXPECT_NEAR(out.clip.fps(), model.profile.frame_rate, 1e-9);
  ASSERT_EQ(out.reach.size(), 2u);
  // The first key is placed 3 m ahead of the start: the generated root gets there.
  const int hips = out.skeleton_metres.find(model.profile.root_bone);
  ASSERT_GE(hips, 0);
  const Vec3 start = out.world_frames[10].positions[static_cast<size_t>(hips)];
  const Vec3 key = out.world_frames[40].positions[static_cast<size_t>(hips)];
  EXPECT_NEAR(std::hypot(key.x() - start.x(), key.z() - start.z()), 3.0, 0.25);
}

TEST(KeysGeneration, SameInputSameMotion) {
  const RuntimeModel& model = default_model();
  ClipFrameCache clips(model);
  const KeysGeneration a = generate_from_keys(model, two_key_plan(), {}, &clips);
  const KeysGeneration b = generate_from_keys(model, two_key_plan(), {}, &clips);
  ASSERT_EQ(a.clip.num_frames(), b.clip.num_frames());
  for (int f = 0; f < a.clip.num_frames(); ++f) {
    const Pose& pa = a.clip.frames[static_cast<size_t>(f)];
    const Pose& pb = b.clip.frames[static_cast<size_t>(f)];
    for (size_t j = 0; j < pa.rotations.size(); ++j) {
      ASSERT_EQ(pa.rotations[j].coeffs(), pb.rotations[j].coeffs()) << "frame " << f;
    }
  }
}

void expect_error(const KeysFile& plan, const std::string& fragment) {
  const RuntimeModel& model = default_model();
  ClipFrameCache clips(model);
  try {
    generate_from_keys(model, plan, {}, &clips);
    ADD_FAILURE() << "no error; expected one containing: " << fragment;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(KeysGeneration, BadPlansNameTheKey) {
  KeysFile plan = two_key_plan();
  plan.path = "keys.json";
  plan.keys[1].pose.frame = 100000;
  expect_error(plan, "keys.json: keys[1]: ");
  expect_error(plan, "out of range");

  plan = two_key_plan();
  plan.keys[0].pose.clip = "/nonexistent/clip.bvh";
  expect_error(plan, "keys[0]: /nonexistent/clip.bvh: no such file");

  plan = two_key_plan();
  plan.keys[1].time_s = plan.keys[0].time_s + 0.001;
  expect_error(plan, "less than one frame after the previous key");

  plan = two_key_plan();
  plan.keys[1].style = {{"no-such-style", 1.0}};
  expect_error(plan, "unknown style \"no-such-style\"");

  plan = two_key_plan();
  plan.keys.clear();
  expect_error(plan, "no keys");
}

TEST(StyleNames, ExactSuffixUnknownAndAmbiguous) {
  RuntimeModel model;
  model.style_labels = {"dataset-1_happy", "dataset-1_normal", "dataset-2_normal"};
  EXPECT_EQ(resolve_style_weights(model, {}, "k"), std::vector<float>());
  EXPECT_EQ(resolve_style_weights(model, {{"happy", 2.0}}, "k"),
            (std::vector<float>{1.0f, 0.0f, 0.0f}));
  EXPECT_EQ(resolve_style_weights(model, {{"dataset-2_normal", 1.0}, {"happy", 1.0}}, "k"),
            (std::vector<float>{0.5f, 0.0f, 0.5f}));
  EXPECT_THROW(resolve_style_weights(model, {{"normal", 1.0}}, "k"), Error);  // ambiguous
  EXPECT_THROW(resolve_style_weights(model, {{"sad", 1.0}}, "k"), Error);
  EXPECT_THROW(resolve_style_weights(model, {{"happy", 0.0}}, "k"), Error);
  model.style_labels.clear();
  EXPECT_THROW(resolve_style_weights(model, {{"happy", 1.0}}, "k"), Error);
}

}  // namespace
}  // namespace mib
