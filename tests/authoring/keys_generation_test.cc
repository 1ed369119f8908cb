// generate_from_keys on the shipped default model and the example clips: what `mib generate
// --keys` and the authoring tool produce; partial keys (pinned joints, effectors, keys without a
// pose) and their errors; the foot sliding bound with and without foot IK.
#include "mib/authoring/keys_generation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "mib/authoring/style_names.h"
#include "mib/core/contacts.h"
#include "mib/core/rotation.h"
#include "mib/offline/error.h"
#include "mib/runtime/foot_ik.h"
#include "shipped_model.h"

namespace mib {
namespace {

const std::string kSource = MIB_SOURCE_DIR;

using test::default_model;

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

// Where a relative placement puts a key pose (what generate_from_keys does to it).
KeyPose placed(const KeyPose& key, const RootTransform& start, double x, double z) {
  RootTransform root;
  root.position = start.point_to_world(Vec3(x, 0.0, z));
  root.position.y() = 0.0;
  root.rotation = start.rotation;
  KeyPose out = key;
  const Quat turn = root.rotation * key.root.rotation.conjugate();
  for (size_t j = 0; j < out.pose.positions.size(); ++j) {
    out.pose.positions[j] = turn * (key.pose.positions[j] - key.root.position) + root.position;
    out.pose.rotations[j] = (turn * key.pose.rotations[j]).normalized();
  }
  return out;
}

TEST(KeysGeneration, PartialKeyPinsRootAndFeetAndTheHandReachesItsPoint) {
  // examples/keys_partial.json: a walk whose last key pins only the hips and feet of a walking
  // pose 3.6 m ahead and puts the right hand at a point in front of the character.
  const RuntimeModel& model = default_model();
  ClipFrameCache clips(model);
  const KeysFile plan = read_keys_file(kSource + "/examples/keys_partial.json");
  ASSERT_EQ(plan.keys.size(), 2u);
  ASSERT_TRUE(plan.keys[1].partial());
  const KeysGeneration out = generate_from_keys(model, plan, {}, &clips);
  ASSERT_EQ(out.reach.size(), 2u);
  EXPECT_EQ(out.key_labels[1], "key 2: walk_normal.bvh:33 [Hips, Foot_L, Foot_R] + Hand_R");

  const MotionSequence& start_clip = clips.get(plan.start, "start").sequence;
  const RootTransform start =
      start_clip.roots.roots[static_cast<size_t>(clips.frame_of(plan.start, "start"))];
  const ClipFrameRef& ref = plan.keys[1].pose;
  const KeyPose key = placed(key_pose_at_frame(clips.get(ref, "key").sequence, model.bone_joints,
                                               clips.frame_of(ref, "key")),
                             start, 0.0, 3.6);
  const Skeleton& skeleton = out.skeleton_metres;
  const GlobalPose& at_key = out.world_frames[static_cast<size_t>(out.key_frames[1])];
  for (const char* name : {"Hips", "Foot_L", "Foot_R"}) {
    const size_t j = static_cast<size_t>(skeleton.find(name));
    EXPECT_LT((at_key.positions[j] - key.pose.positions[j]).norm(), 1e-3) << name;
    EXPECT_LT(quat_angle_between(at_key.rotations[j], key.pose.rotations[j]), 1e-6) << name;
  }
  const Vec3 point = start.point_to_world(Vec3(-0.25, 1.15, 3.9));
  const size_t hand = static_cast<size_t>(skeleton.find("Hand_R"));
  EXPECT_LT((at_key.positions[hand] - point).norm(), 1e-3);

  const ReachError& reach = out.reach[1];
  EXPECT_EQ(reach.pinned, 3);
  EXPECT_EQ(reach.effectors, 3);  // the feet (pinned) and the hand
  EXPECT_LT(reach.residual_m, 1e-3);
  std::printf(
      "keys_partial.json key 2 before correction: pinned %.1f cm %.1f deg, effectors "
      "%.1f cm (max %.1f cm); after: %.4f mm\n",
      100.0 * reach.position_m, radians_to_degrees(reach.rotation_rad), 100.0 * reach.effector_m,
      100.0 * reach.effector_max_m, 1000.0 * reach.residual_m);

  // The joints nobody pinned stay a body: finite, every bone its length.
  const int hips = skeleton.find(model.profile.root_bone);
  for (size_t f = 0; f < out.world_frames.size(); ++f) {
    const GlobalPose& pose = out.world_frames[f];
    for (int j = hips + 1; j < skeleton.num_joints(); ++j) {
      const size_t parent = static_cast<size_t>(skeleton.joint(j).parent);
      ASSERT_TRUE(pose.positions[static_cast<size_t>(j)].allFinite()) << f;
      ASSERT_NEAR((pose.positions[static_cast<size_t>(j)] - pose.positions[parent]).norm(),
                  skeleton.joint(j).offset.norm(), 1e-9)
          << "frame " << f << " " << skeleton.joint(j).name;
    }
  }
}

TEST(KeysGeneration, KeysWithoutAPoseReachTheirEffectors) {
  // Both hands at points 1 m past the first key, the body the character's own: no clip.
  const RuntimeModel& model = default_model();
  ClipFrameCache clips(model);
  KeysFile plan = two_key_plan();
  plan.keys.resize(1);
  KeySpec reach;
  reach.time_s = 2.0;
  reach.place = Placement{0.0, 4.2, 0.0, true};
  reach.effectors = {{"Hand_L", 0.3, 1.1, 4.5}, {"Hand_R", -0.3, 1.1, 4.5}};
  plan.keys.push_back(reach);
  const KeysGeneration out = generate_from_keys(model, plan, {}, &clips);
  EXPECT_EQ(out.key_labels[1], "key 2: place + Hand_L + Hand_R");
  const RootTransform start =
      clips.get(plan.start, "start")
          .sequence.roots.roots[static_cast<size_t>(clips.frame_of(plan.start, "start"))];
  const GlobalPose& at_key = out.world_frames[static_cast<size_t>(out.key_frames[1])];
  for (const EffectorSpec& e : plan.keys[1].effectors) {
    const size_t j = static_cast<size_t>(out.skeleton_metres.find(e.joint));
    EXPECT_LT((at_key.positions[j] - start.point_to_world(Vec3(e.x, e.y, e.z))).norm(), 1e-3)
        << e.joint;
  }
  EXPECT_EQ(out.reach[1].pinned, 0);
  EXPECT_EQ(out.reach[1].effectors, 2);
  std::printf(
      "hands at points, key without a pose: effectors %.1f cm (max %.1f cm) before the "
      "correction, %.4f mm after\n",
      100.0 * out.reach[1].effector_m, 100.0 * out.reach[1].effector_max_m,
      1000.0 * out.reach[1].residual_m);
}

// Foot sliding of the shipped model along examples/keys.json (walk -> run -> walk -> elderly
// walk): the horizontal speed of each foot (its contact sensor) on the frames where the output
// holds it in contact (held contact at least 0.9: the smoothed predicted contact, once the
// network has brought the foot to rest), leaving out each segment's last 10% (where the feet are
// let go on purpose, so that the key's feet can be met) and the key frames. Measured (the shipped
// model, trained with phase jitter in session 8): with foot IK and the feet planted over each
// segment (the default) median 0.0 cm/s, 90th percentile 2.0 cm/s, mean 1.5 cm/s over 76 frames
// (3.3 and 4.2 before slid and dragged plants became steps; the streaming runtime's locks alone:
// 0.1, 6.5 and 2.3 cm/s over 78); without foot IK median
// 57 cm/s, mean 79 cm/s. (Before feet were
// taken hold of only once at rest, the network's contacts rose while its feet were still landing:
// 90th percentile 16.1 cm/s, mean 11.5 cm/s over 93 frames, the lock short of the landed foot and
// soon dragged along at its limit.) The bound stated for foot IK: half the contact frames below 1
// cm/s, 90% below 10 cm/s, mean below 6 cm/s. The fastest contact frames (up to about 20 cm/s) are
// where the network moves a held foot on while it still predicts contact, so that the lock is
// dragged at its limit or out of reach of its leg even with the body lowered (foot_ik.h).
struct Sliding {
  std::vector<double> speeds;  // m/s, sorted
  double quantile(double q) const {
    return speeds[std::min(speeds.size() - 1,
                           static_cast<size_t>(q * static_cast<double>(speeds.size())))];
  }
  double mean() const {
    double sum = 0.0;
    for (double v : speeds) sum += v;
    return sum / static_cast<double>(speeds.size());
  }
};

// examples/keys.json in-betweened by the shipped model.
KeysGeneration example_generation(const KeysGenerationOptions& options) {
  const RuntimeModel& model = default_model();
  ClipFrameCache clips(model);
  return generate_from_keys(model, read_keys_file(kSource + "/examples/keys.json"), options,
                            &clips);
}

Sliding foot_sliding(bool foot_ik) {
  const RuntimeModel& model = default_model();
  KeysGenerationOptions options;
  options.foot_ik = foot_ik;
  const KeysGeneration out = example_generation(options);
  std::vector<ContactSensor> sensors;
  std::string error;
  EXPECT_TRUE(resolve_contact_sensors(model.profile, out.skeleton_metres, &sensors, &error));
  Sliding sliding;
  const double fps = model.profile.frame_rate;
  for (size_t c = 0; c < sensors.size(); ++c) {
    if (!is_foot_joint(out.skeleton_metres, model.profile, sensors[c].joint)) continue;
    int previous_key = out.context_frames;
    size_t k = 0;
    for (int f = out.context_frames + 1; f < static_cast<int>(out.world_frames.size()); ++f) {
      while (f > out.key_frames[k]) previous_key = out.key_frames[k++];
      const double left = out.key_frames[k] - f;
      if (left < 0.1 * (out.key_frames[k] - previous_key)) continue;
      if (out.contacts[static_cast<size_t>(f)][c] < 0.9f) continue;
      const Vec3 a = contact_sensor_position(
          out.skeleton_metres, out.world_frames[static_cast<size_t>(f - 1)], sensors[c]);
      const Vec3 b = contact_sensor_position(out.skeleton_metres,
                                             out.world_frames[static_cast<size_t>(f)], sensors[c]);
      sliding.speeds.push_back(std::hypot(b.x() - a.x(), b.z() - a.z()) * fps);
    }
  }
  std::sort(sliding.speeds.begin(), sliding.speeds.end());
  return sliding;
}

TEST(KeysGeneration, FootIkKeepsFeetInContactFromSliding) {
  const Sliding with_ik = foot_sliding(true);
  const Sliding without = foot_sliding(false);
  ASSERT_GT(with_ik.speeds.size(), 60u);
  ASSERT_GT(without.speeds.size(), 60u);
  std::printf(
      "foot speed in contact, with foot IK: median %.1f cm/s, 90%% %.1f cm/s, mean %.1f "
      "cm/s, max %.1f cm/s (%zu frames); without: median %.1f, 90%% %.1f, mean %.1f cm/s\n",
      100 * with_ik.quantile(0.5), 100 * with_ik.quantile(0.9), 100 * with_ik.mean(),
      100 * with_ik.speeds.back(), with_ik.speeds.size(), 100 * without.quantile(0.5),
      100 * without.quantile(0.9), 100 * without.mean());
  EXPECT_LT(with_ik.quantile(0.5), 0.01);
  EXPECT_LT(with_ik.quantile(0.9), 0.10);
  EXPECT_LT(with_ik.mean(), 0.06);
  // Without foot IK the feet slide several times as fast.
  EXPECT_GT(without.quantile(0.5), 0.2);
  EXPECT_GT(without.mean(), 5.0 * with_ik.mean());
}

// Resting toe tips along examples/keys.json: the mean horizontal speed of each toe tip (the end
// of the foot's chain) on the generated frames where it stays within 2 cm of the floor the
// context stood on (its lowest toe tip). Measured (the shipped model): with the feet planted over
// each segment (the default) 1.6 cm/s (11.0 before slid and dragged plants became steps); as the
// streaming runtime holds them, 92.3 cm/s with the
// feet locked only and 73.3 with the toes planted on the output too. The streaming runtime's are
// not lower because a tip is let go where holding it would take more than the lock's limit (a foot
// skimming the floor in a run's swing) or where the feet are let go toward a key; a segment's
// plants know each foot's whole time on the floor and hold it at one place.
double resting_toe_speed(const KeysGenerationOptions& options) {
  const KeysGeneration out = example_generation(options);
  const Skeleton& skeleton = out.skeleton_metres;
  auto tip = [&](const GlobalPose& pose, int joint) {
    const size_t j = static_cast<size_t>(joint);
    const Vec3 offset = skeleton.joint(joint).end_site.value_or(Vec3::Zero());
    return Vec3(pose.positions[j] + pose.rotations[j] * offset);
  };
  std::vector<int> tips;
  for (const char* toe : {"Toes_L", "Toes_R"})
    tips.push_back(skeleton.chain_end(skeleton.find(toe)));
  double floor = std::numeric_limits<double>::infinity();
  for (int f = 0; f <= out.context_frames; ++f) {
    for (int t : tips)
      floor = std::min(floor, tip(out.world_frames[static_cast<size_t>(f)], t).y());
  }
  double sum = 0.0;
  int frames = 0;
  for (int t : tips) {
    for (size_t f = static_cast<size_t>(out.context_frames) + 1; f < out.world_frames.size(); ++f) {
      const Vec3 a = tip(out.world_frames[f - 1], t);
      const Vec3 b = tip(out.world_frames[f], t);
      if (std::max(a.y(), b.y()) > floor + 0.02) continue;
      sum += std::hypot(b.x() - a.x(), b.z() - a.z()) * default_model().profile.frame_rate;
      ++frames;
    }
  }
  EXPECT_GT(frames, 30);
  return frames > 0 ? sum / frames : 0.0;
}

TEST(KeysGeneration, PlantingTheFeetHoldsRestingToesStill) {
  KeysGenerationOptions streaming;
  streaming.plant_feet_over_segment = false;
  const double locked = resting_toe_speed(streaming);
  streaming.plant_toes = true;
  const double toes = resting_toe_speed(streaming);
  const double planted = resting_toe_speed(KeysGenerationOptions{});
  std::printf(
      "resting toe speed: feet locked %.1f cm/s, toes planted too %.1f cm/s, feet planted over "
      "each segment %.1f cm/s\n",
      100 * locked, 100 * toes, 100 * planted);
  EXPECT_LT(toes, 0.9 * locked);
  EXPECT_LT(planted, 0.05 * locked);
}

std::string plan_error(const std::string& last_key) {
  const std::string examples = kSource + "/examples/";
  const std::string text = "{\"start\": {\"clip\": \"" + examples +
                           "walk_normal.bvh\", \"frame\": 45},\n\"keys\": [\n{\"clip\": \"" +
                           examples + "walk_normal.bvh\", \"frame\": 15, \"time\": 1.5},\n" +
                           last_key + "\n]}";
  const RuntimeModel& model = default_model();
  ClipFrameCache clips(model);
  try {
    generate_from_keys(model, parse_keys_file(text, "keys.json"), {}, &clips);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(KeysGeneration, BadPartialKeysNameTheKeyLineAndWhatTheModelHas) {
  const std::string key =
      "{\"clip\": \"" + kSource + "/examples/walk_normal.bvh\", \"frame\": 33, \"time\": 3.0, ";
  EXPECT_EQ(plan_error(key + "\"joints\": [\"Hips\", \"Foot\"]}"),
            "keys.json:4: keys[1].joints: no joint \"Foot\" in the model's skeleton (the joints a "
            "key can pin: Hips, Hand_L, Hand_R, Foot_L, Foot_R)");
  EXPECT_EQ(plan_error(key + "\"joints\": [\"Head\"]}"),
            "keys.json:4: keys[1].joints: \"Head\" cannot be pinned (the joints a key can pin: "
            "Hips, Hand_L, Hand_R, Foot_L, Foot_R; the model fills in the others)");
  EXPECT_EQ(plan_error(key + "\"effectors\": {\"RightHand\": [0, 1, 3]}}"),
            "keys.json:4: keys[1].effectors: no joint \"RightHand\" in the model's skeleton (the "
            "model's end effectors: Hand_L, Hand_R, Foot_L, Foot_R)");
  EXPECT_EQ(plan_error(key + "\"effectors\": {\"Hips\": [0, 1, 3]}}"),
            "keys.json:4: keys[1].effectors: \"Hips\" is not an end effector (the model's end "
            "effectors: Hand_L, Hand_R, Foot_L, Foot_R)");
  const std::string far = plan_error(key + "\"effectors\": {\"Hand_R\": [0, 1, 30]}}");
  EXPECT_EQ(far.rfind("keys.json:4: keys[1]: effector Hand_R cannot reach its target: ", 0), 0u)
      << far;
  EXPECT_NE(far.find("out of the reach of its limb (from UpperArm_R) in the key pose"),
            std::string::npos)
      << far;
  // Without a pose, the reach is checked against the character's own body when the key is set.
  const std::string no_pose = plan_error(
      "{\"time\": 3.0, \"place\": {\"position\": [0, 3.6], \"relative\": true}, "
      "\"effectors\": {\"Foot_L\": [0, 2.5, 3.6]}}");
  EXPECT_EQ(no_pose.rfind("keys.json:4: keys[1]: effector Foot_L cannot reach its target: ", 0), 0u)
      << no_pose;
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
