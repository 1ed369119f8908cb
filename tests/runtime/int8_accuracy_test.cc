// int8 weights and expert skipping against float32 on the shipped trained models, in-betweening
// real motion: the Bandai-Namco model through the two first keys of examples/keys.json (without
// the path), the LaFAN1 model through transitions inside a test-subject clip of the data root.
//
// Two measures per configuration: the network's error on the inputs the float32 controller
// recorded, in units of the output deviation (NMSE: the mean squared error over every output and
// frame; the network's outputs are normalised to unit variance in training), and the distance
// between each joint of the configuration's own closed-loop motion and the same joint of the
// float32 motion at the same frame (mean and largest over joints and frames). The closed loop
// amplifies any difference (bf16 weights, 1e-7 NMSE, already move joints by centimetres), so
// bf16 is printed as the yardstick. The bounds are what the release build measures
// (docs/runtime_speed.md has the numbers) with a margin; skipping experts is bounded by its NMSE
// only: it makes another motion, centimetres to decimetres away from the float32 one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "mib/core/motion_sequence.h"
#include "mib/core/rotation.h"
#include "mib/offline/bvh.h"
#include "mib/runtime/controller.h"
#include "mib/runtime/model.h"
#include "mib/runtime/moe_network.h"
#include "test_support.h"

namespace mib {
namespace {

const std::string kSource = MIB_SOURCE_DIR;

struct Placement {
  double x = 0.0, z = 0.0, facing_deg = 0.0;  // metres and degrees in the start's root frame
};

struct KeySource {
  int clip = 0;  // index into the plan's clips
  int frame = 0;
  int frames = 0;  // from the previous key (or the start)
  std::optional<Placement> place;
};

struct Plan {
  std::vector<MotionSequence> clips;
  int start_clip = 0;
  int start_frame = 0;
  std::vector<KeySource> keys;
};

// Frames [first, last] of a BVH file with a margin for the root smoothing, as a sequence of the
// model's character.
MotionSequence read_sequence(const RuntimeModel& model, const std::string& path, int first,
                             int last, int* offset) {
  Clip clip = read_bvh(path);
  const int margin = 60;
  const int from = std::max(0, first - margin);
  const int to = std::min(clip.num_frames(), last + margin + 1);
  clip.frames = std::vector<Pose>(clip.frames.begin() + from, clip.frames.begin() + to);
  *offset = from;
  MotionSequence sequence;
  std::string error;
  EXPECT_TRUE(build_motion_sequence(clip, model.profile, {}, &sequence, &error)) << error;
  return sequence;
}

// `key` moved rigidly so that its root lands on `root`.
void move_key(const RootTransform& root, KeyPose* key) {
  const Quat turn = (root.rotation * key->root.rotation.conjugate()).normalized();
  for (size_t j = 0; j < key->pose.positions.size(); ++j) {
    key->pose.positions[j] = root.position + turn * (key->pose.positions[j] - key->root.position);
    key->pose.rotations[j] = (turn * key->pose.rotations[j]).normalized();
  }
  for (Vec3& v : key->velocities) v = turn * v;
  key->root = root;
}

struct Motion {
  std::vector<Eigen::VectorXf> inputs;  // the network input of every step
  std::vector<GlobalPose> poses;        // the pose after every step
};

Motion generate(const RuntimeModel& model, const Plan& plan, const MoeOptions& network) {
  ControllerOptions options;
  options.network = network;
  InBetweeningController controller(model, options);
  std::string error;
  const MotionSequence& start = plan.clips[static_cast<size_t>(plan.start_clip)];
  EXPECT_TRUE(controller.start(start, plan.start_frame, &error)) << error;
  const RootTransform start_root = start.roots.roots[static_cast<size_t>(plan.start_frame)];
  Motion motion;
  for (const KeySource& source : plan.keys) {
    KeyPose key = key_pose_at_frame(plan.clips[static_cast<size_t>(source.clip)], model.bone_joints,
                                    source.frame);
    if (source.place) {
      RootTransform root;
      root.position = start_root.point_to_world(Vec3(source.place->x, 0.0, source.place->z));
      root.position.y() = 0.0;
      root.rotation =
          (start_root.rotation * quat_from_yaw(degrees_to_radians(source.place->facing_deg)))
              .normalized();
      move_key(root, &key);
    }
    EXPECT_TRUE(controller.set_target(key, source.frames, {}, &error)) << error;
    while (controller.has_target()) {
      controller.step();
      motion.inputs.push_back(controller.input());
      motion.poses.push_back(controller.pose());
    }
  }
  return motion;
}

struct Accuracy {
  double nmse = 0.0;        // network outputs on the float32 motion's inputs
  double largest_cm = 0.0;  // closed-loop joint positions against the float32 motion's
  double mean_cm = 0.0;     // the same, mean over frames and joints
  double mean_experts = 0.0;
};

Accuracy measure(const RuntimeModel& model, const Plan& plan, const Motion& reference,
                 const MoeOptions& options) {
  MoeNetwork exact(model);
  MoeNetwork network(model, options);
  Eigen::VectorXf expected(exact.output_size()), y(network.output_size());
  const Eigen::ArrayXf deviation = model.weights.output_std.array();
  Accuracy a;
  for (const Eigen::VectorXf& x : reference.inputs) {
    exact.predict(x, expected);
    network.predict(x, y);
    a.nmse += static_cast<double>(((y - expected).array() / deviation).square().sum());
    a.mean_experts += network.active_experts();
  }
  const double frames = static_cast<double>(reference.inputs.size());
  a.nmse /= frames * static_cast<double>(y.size());
  a.mean_experts /= frames;
  const Motion motion = generate(model, plan, options);
  EXPECT_EQ(motion.poses.size(), reference.poses.size());
  double count = 0.0;
  for (size_t f = 0; f < std::min(motion.poses.size(), reference.poses.size()); ++f) {
    for (size_t j = 0; j < motion.poses[f].positions.size(); ++j) {
      const double d = (motion.poses[f].positions[j] - reference.poses[f].positions[j]).norm();
      a.largest_cm = std::max(a.largest_cm, 100.0 * d);
      a.mean_cm += 100.0 * d;
      count += 1.0;
    }
  }
  a.mean_cm /= std::max(1.0, count);
  return a;
}

struct Bound {
  const char* name;
  MoeOptions options;
  double nmse;        // at most
  double mean_cm;     // at most; 0: not checked (printed only)
  double largest_cm;  // at most; 0: not checked
};

void check(const char* model_name, const RuntimeModel& model, const Plan& plan,
           const std::vector<Bound>& bounds) {
  const Motion reference = generate(model, plan, MoeOptions{});
  ASSERT_FALSE(reference.inputs.empty());
  for (const Bound& bound : bounds) {
    const Accuracy a = measure(model, plan, reference, bound.options);
    std::printf(
        "[ info ] %s, %s: NMSE %.3g, %.2f experts; joints against float32: largest %.3f cm, mean "
        "%.3f cm\n",
        model_name, bound.name, a.nmse, a.mean_experts, a.largest_cm, a.mean_cm);
    EXPECT_LE(a.nmse, bound.nmse) << bound.name;
    if (bound.mean_cm > 0.0) {
      EXPECT_LE(a.mean_cm, bound.mean_cm) << bound.name;
    }
    if (bound.largest_cm > 0.0) {
      EXPECT_LE(a.largest_cm, bound.largest_cm) << bound.name;
    }
  }
}

const MoeOptions kBf16{.weights = WeightPrecision::kBFloat16};
const MoeOptions kInt8{.weights = WeightPrecision::kInt8};
const MoeOptions kInt8Portable{.weights = WeightPrecision::kInt8, .simd = false};
const MoeOptions kInt8Skip02{.skip_gate_below = 0.02f, .weights = WeightPrecision::kInt8};
const MoeOptions kInt8Skip05{.skip_gate_below = 0.05f, .weights = WeightPrecision::kInt8};
const MoeOptions kInt8Skip10{.skip_gate_below = 0.1f, .weights = WeightPrecision::kInt8};
const MoeOptions kFp16Skip05{.skip_gate_below = 0.05f, .weights = WeightPrecision::kFloat16};

TEST(Int8Accuracy, BandaiNamcoModelOnTheExampleKeys) {
  RuntimeModel model;
  std::string error;
  ASSERT_TRUE(read_model(kSource + "/models/bandai-namco.mib", &model, &error)) << error;
  Plan plan;
  int offset = 0;
  for (const char* name : {"walk_normal.bvh", "run_normal.bvh"}) {
    plan.clips.push_back(read_sequence(model, kSource + "/examples/" + name, 0, 1 << 20, &offset));
  }
  // examples/keys.json: start at walk_normal.bvh:45; run_normal.bvh:30 at 1.5 s, 3.5 m ahead;
  // walk_normal.bvh:30 at 3.5 s, at (2.5, 7) m facing 90 degrees (30 fps).
  plan.start_frame = 45;
  plan.keys = {{1, 30, 45, Placement{0.0, 3.5, 0.0}}, {0, 30, 60, Placement{2.5, 7.0, 90.0}}};
  check("bandai-namco", model, plan,
        {{"bf16", kBf16, 1e-5, 0.0, 0.0},
         {"int8", kInt8, 1e-4, 3.0, 25.0},
         {"int8 portable", kInt8Portable, 1e-4, 3.0, 25.0},
         {"int8 skip 0.02", kInt8Skip02, 1e-2, 0.0, 0.0},
         {"int8 skip 0.05", kInt8Skip05, 5e-2, 0.0, 0.0},
         {"fp16 skip 0.05", kFp16Skip05, 5e-2, 0.0, 0.0},
         {"int8 skip 0.1", kInt8Skip10, 2e-1, 0.0, 0.0}});
}

TEST(Int8Accuracy, Lafan1ModelInsideATestClip) {
  MIB_REQUIRE_DATA("lafan1/full/multipleActions1_subject4.bvh");
  RuntimeModel model;
  std::string error;
  ASSERT_TRUE(read_model(kSource + "/models/lafan1.mib", &model, &error)) << error;
  Plan plan;
  int offset = 0;
  // Two transitions of 30 and 45 frames inside the clip, the keys where the clip has them.
  const int start = 1000, first = 1030, second = 1075;
  plan.clips.push_back(read_sequence(
      model, test::data_path("lafan1/full/multipleActions1_subject4.bvh"), start, second, &offset));
  plan.start_frame = start - offset;
  plan.keys = {{0, first - offset, first - start, std::nullopt},
               {0, second - offset, second - first, std::nullopt}};
  check("lafan1", model, plan,
        {{"bf16", kBf16, 1e-5, 0.0, 0.0},
         {"int8", kInt8, 1e-4, 5.0, 25.0},
         {"int8 skip 0.02", kInt8Skip02, 1e-2, 0.0, 0.0},
         {"int8 skip 0.05", kInt8Skip05, 5e-2, 0.0, 0.0},
         {"fp16 skip 0.05", kFp16Skip05, 5e-2, 0.0, 0.0},
         {"int8 skip 0.1", kInt8Skip10, 2e-1, 0.0, 0.0}});
}

}  // namespace
}  // namespace mib
