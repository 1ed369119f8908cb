// `mib bench (--model M | --paper-size) [--json F] [--seconds S] [--characters N] [--threads T]`:
// how fast the runtime steps characters on this machine.
//
// (a) Latency of one character on one thread, per frame: full controller steps (encode, network,
//     decode, foot IK) of a character that starts standing in its rest pose and keeps walking
//     toward keyframes set 2 m ahead every 2 s; and the network alone on the inputs of that walk.
//     For float32, fp16, bf16 and int8 weights, each with and without skipping experts of gate
//     < 0.05 (int8 also < 0.02 and < 0.1). The network alone runs on the float32 walk's inputs,
//     so that every configuration's bytes and time are for the same frames.
// (b) Throughput: steps per second of a crowd (crowd.h) on T threads, and the characters that
//     rate would keep at 30 Hz, at a few crowd sizes; and one thread's batch network alone on
//     that many of the float32 walk's inputs.
// (c) The reference limit: this machine's single-thread streaming read bandwidth, measured in the
//     same run, and the weight bytes each frame reads; bytes / bandwidth is the latency a
//     bandwidth-bound network pass cannot beat.
// (d) Accuracy: each configuration's network outputs against float32's on the inputs the float32
//     walk recorded (normalised mean squared error, largest error), and a whole walk's joint
//     positions against the float32 walk's (300 frames with --seconds 2).
// --paper-size builds a random model of the paper's size in memory (22 bones, 5 contacts,
// 5 phase channels: 784 inputs, 757 outputs; 8 experts, hidden 512, gating hidden 128) whose
// statistics come from encodings of the standing walk, so that it can be timed without a trained
// model. Timings on a shared machine vary: compare ratios within one run; the load average is
// reported with the numbers.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "commands.h"
#include "mib/core/character_state.h"
#include "mib/core/feature_layout.h"
#include "mib/core/kinematics.h"
#include "mib/core/motion_sequence.h"
#include "mib/core/phase_series.h"
#include "mib/core/training_sample.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/runtime/controller.h"
#include "mib/runtime/crowd.h"
#include "mib/runtime/model.h"
#include "mib/runtime/moe_batch_network.h"
#include "mib/runtime/moe_network.h"

namespace mib::cli {
namespace {

using nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

struct BenchOptions {
  std::string model_path;
  bool paper_size = false;
  std::string json_path;
  double seconds = 1.0;
  std::vector<int> characters;
  int threads = 2;
};

// CPU seconds of the whole process (all threads): unlike wall time, not inflated by other
// programs on a loaded machine.
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// ---- The paper-size random model.

Skeleton humanoid_skeleton() {
  struct Spec {
    const char* name;
    const char* parent;
    double x, y, z;
  };
  // Centimetres, Y up; the rest pose faces +Z.
  const Spec specs[] = {
      {"Hips", "", 0, 95, 0},
      {"LeftUpLeg", "Hips", 9, -5, 0},
      {"LeftLeg", "LeftUpLeg", 0, -42, 0},
      {"LeftFoot", "LeftLeg", 0, -42, 0},
      {"LeftToe", "LeftFoot", 0, -6, 13},
      {"RightUpLeg", "Hips", -9, -5, 0},
      {"RightLeg", "RightUpLeg", 0, -42, 0},
      {"RightFoot", "RightLeg", 0, -42, 0},
      {"RightToe", "RightFoot", 0, -6, 13},
      {"Spine", "Hips", 0, 10, 0},
      {"Spine1", "Spine", 0, 12, 0},
      {"Spine2", "Spine1", 0, 12, 0},
      {"Neck", "Spine2", 0, 14, 0},
      {"Head", "Neck", 0, 10, 0},
      {"LeftShoulder", "Spine2", 4, 10, 0},
      {"LeftArm", "LeftShoulder", 14, 0, 0},
      {"LeftForeArm", "LeftArm", 28, 0, 0},
      {"LeftHand", "LeftForeArm", 25, 0, 0},
      {"RightShoulder", "Spine2", -4, 10, 0},
      {"RightArm", "RightShoulder", -14, 0, 0},
      {"RightForeArm", "RightArm", -28, 0, 0},
      {"RightHand", "RightForeArm", -25, 0, 0},
  };
  std::vector<Joint> joints;
  for (const Spec& s : specs) {
    Joint joint;
    joint.name = s.name;
    for (size_t p = 0; p < joints.size(); ++p) {
      if (joints[p].name == s.parent) joint.parent = static_cast<int>(p);
    }
    joint.offset = Vec3(s.x, s.y, s.z);
    joint.channels = {Channel::kZrotation, Channel::kXrotation, Channel::kYrotation};
    if (joints.empty()) {
      joint.channels.insert(joint.channels.begin(),
                            {Channel::kXposition, Channel::kYposition, Channel::kZposition});
    }
    joints.push_back(std::move(joint));
  }
  for (Joint& joint : joints) {
    if (joint.name == "Head" || joint.name.ends_with("Toe") || joint.name.ends_with("Hand")) {
      joint.end_site = Vec3(0, 8, 0);
    }
  }
  return Skeleton(std::move(joints));
}

SkeletonProfile humanoid_profile() {
  SkeletonProfile profile;
  profile.name = "paper-size";
  profile.root_bone = "Hips";
  profile.left_hip = "LeftUpLeg";
  profile.right_hip = "RightUpLeg";
  profile.left_shoulder = "LeftArm";
  profile.right_shoulder = "RightArm";
  for (const char* bone : {"LeftFoot", "LeftToe", "RightFoot", "RightToe", "Hips"}) {
    ContactBone contact;
    contact.bone = bone;
    profile.contacts.push_back(contact);
  }
  for (const char* side : {"UpLeg", "Leg", "Foot", "Toe", "Shoulder", "Arm", "ForeArm", "Hand"}) {
    profile.mirror_pairs.emplace_back(std::string("Left") + side, std::string("Right") + side);
  }
  profile.unit_scale = 0.01;
  profile.frame_rate = 30.0;
  return profile;
}

// `frames` frames of the rest pose with the hips moved from `from` to `to` (centimetres).
Clip rest_clip(const Skeleton& skeleton, double fps, int frames, const Vec3& from, const Vec3& to) {
  Clip clip;
  clip.skeleton = skeleton;
  clip.frame_time = 1.0 / fps;
  for (int f = 0; f < frames; ++f) {
    Pose pose = rest_pose(skeleton);
    const double t = frames > 1 ? static_cast<double>(f) / (frames - 1) : 0.0;
    pose.translations[0] = from + t * (to - from);
    clip.frames.push_back(std::move(pose));
  }
  return clip;
}

MotionSequence sequence_of(const Clip& clip, const SkeletonProfile& profile) {
  MotionSequence sequence;
  std::string error;
  if (!build_motion_sequence(clip, profile, {}, &sequence, &error)) {
    throw Error("bench: cannot build a motion sequence: " + error);
  }
  return sequence;
}

DenseLayer random_layer(int out, int in, std::mt19937& rng) {
  const float bound = std::sqrt(3.0f / static_cast<float>(in));
  std::uniform_real_distribution<float> weight(-bound, bound), bias(-0.5f, 0.5f);
  DenseLayer layer;
  layer.weight.resize(out, in);
  for (Eigen::Index i = 0; i < layer.weight.size(); ++i) layer.weight.data()[i] = weight(rng);
  layer.bias.resize(out);
  for (Eigen::Index i = 0; i < out; ++i) layer.bias[i] = bias(rng);
  return layer;
}

RuntimeModel paper_size_model() {
  RuntimeModel model;
  model.skeleton = humanoid_skeleton();
  model.profile = humanoid_profile();
  model.bone_joints = feature_bones(model.skeleton, 0);
  for (int j : model.bone_joints) model.bones.push_back(model.skeleton.joint(j).name);
  for (const ContactBone& c : model.profile.contacts) model.contacts.push_back(c.bone);
  model.dims = FeatureDims{.joints = static_cast<int>(model.bone_joints.size()),
                           .contacts = static_cast<int>(model.contacts.size()),
                           .phase_channels = 5,
                           .styles = 0};
  const FeatureLayout layout(model.dims);
  MoeWeights& w = model.weights;
  const FeatureBlock& phases = layout.block(InputBlock::kPhases);
  for (int i = 0; i < layout.input_size(); ++i) {
    (i >= phases.offset && i < phases.end() ? w.gating_inputs : w.main_inputs).push_back(i);
  }
  std::mt19937 rng(2023);
  constexpr int kExperts = 8, kHidden = 512, kGatingHidden = 128;
  const int gating_in = static_cast<int>(w.gating_inputs.size());
  w.gating = {random_layer(kGatingHidden, gating_in, rng),
              random_layer(kGatingHidden, kGatingHidden, rng),
              random_layer(kExperts, kGatingHidden, rng)};
  // A few dominant experts per input, as trained gates have.
  std::normal_distribution<float> spread(0.0f, 2.5f);
  for (int e = 0; e < kExperts; ++e) w.gating[2].bias[e] = spread(rng);
  const int ins[3] = {static_cast<int>(w.main_inputs.size()), kHidden, kHidden};
  const int outs[3] = {kHidden, kHidden, layout.output_size()};
  w.main.resize(3);
  for (int l = 0; l < 3; ++l) {
    for (int e = 0; e < kExperts; ++e)
      w.main[l].experts.push_back(random_layer(outs[l], ins[l], rng));
  }
  // The last layer damped and the statistics of a walk, so that predictions stay near poses.
  for (DenseLayer& e : w.main[2].experts) {
    e.weight *= 0.05f;
    e.bias *= 0.05f;
  }
  const Clip walk = rest_clip(model.skeleton, 30.0, 120, Vec3(0, 95, 0), Vec3(0, 95, 400));
  const MotionSequence sequence = sequence_of(walk, model.profile);
  PhaseSeries series;
  series.fps = 30.0;
  series.resize(sequence.num_frames(), model.dims.phase_channels);
  for (int f = 0; f < sequence.num_frames(); ++f) {
    for (int c = 0; c < model.dims.phase_channels; ++c) {
      series.phase(f, c) = static_cast<float>(std::fmod((1.0 + 0.25 * c) * f / 30.0, 1.0));
      series.frequency(f, c) = static_cast<float>(1.0 + 0.25 * c);
      series.amplitude(f, c) = 0.5f;
    }
  }
  TrainingSampleEncoder encoder(layout, model.bone_joints);
  Eigen::MatrixXd xs(layout.input_size(), 0), ys(layout.output_size(), 0);
  Eigen::VectorXf x(layout.input_size()), y(layout.output_size());
  for (int f = 0; f + 31 < sequence.num_frames(); f += 2) {
    if (!encoder.encode(sequence, &series, {}, f, 30.0, x, y)) continue;
    xs.conservativeResize(Eigen::NoChange, xs.cols() + 1);
    ys.conservativeResize(Eigen::NoChange, ys.cols() + 1);
    xs.col(xs.cols() - 1) = x.cast<double>();
    ys.col(ys.cols() - 1) = y.cast<double>();
  }
  const auto stats = [](const Eigen::MatrixXd& m, Eigen::VectorXf* mean, Eigen::VectorXf* std) {
    const Eigen::VectorXd mu = m.rowwise().mean();
    *mean = mu.cast<float>();
    *std = ((m.colwise() - mu).array().square().rowwise().mean()).sqrt().max(1e-2).cast<float>();
  };
  stats(xs, &w.input_mean, &w.input_std);
  stats(ys, &w.output_mean, &w.output_std);
  model.metadata_json = R"({"note": "random paper-size model of mib bench"})";
  if (const std::string problem = validate_model(model); !problem.empty()) {
    throw Error("bench: the paper-size model is inconsistent: " + problem);
  }
  return model;
}

// ---- The walk: standing in the rest pose, then keyframes 2 m ahead every 2 s.

class Walk {
 public:
  explicit Walk(const RuntimeModel& model) : model_(model) {
    const Skeleton& s = model.skeleton;
    const Vec3 hips = s.joint(0).offset;
    context_ = sequence_of(rest_clip(s, model.profile.frame_rate, 40, hips, hips), model.profile);
    forward_ = context_.roots.roots.back().forward();
    forward_.y() = 0.0;
    if (forward_.norm() < 1e-6) forward_ = Vec3::UnitZ();
    forward_.normalize();
  }

  void start(InBetweeningController& c, int lane) const {
    std::string error;
    if (!c.start(context_, context_.num_frames() - 1, &error)) throw Error("bench: " + error);
    legs_[&c] = 0;
    lanes_[&c] = lane;
    retarget(c);
  }

  // Sets the next keyframe when the last one is reached.
  void retarget(InBetweeningController& c) const {
    if (c.has_target()) return;
    const int leg = ++legs_[&c];
    const double unit = model_.profile.unit_scale;
    const Vec3 side = Vec3::UnitY().cross(forward_) * (1.5 * lanes_[&c] / unit);
    const Vec3 hips = model_.skeleton.joint(0).offset + side + forward_ * (2.0 * leg / unit);
    const MotionSequence key = sequence_of(
        rest_clip(model_.skeleton, model_.profile.frame_rate, 2, hips, hips), model_.profile);
    std::string error;
    const int frames = static_cast<int>(std::lround(2.0 * model_.profile.frame_rate));
    if (!c.set_target(key_pose_at_frame(key, model_.bone_joints, 0), frames, {}, &error)) {
      throw Error("bench: " + error);
    }
  }

 private:
  const RuntimeModel& model_;
  MotionSequence context_;
  Vec3 forward_;
  mutable std::map<const InBetweeningController*, int> legs_, lanes_;
};

struct Latency {
  double p50_ms = 0, p99_ms = 0, mean_ms = 0;
  long frames = 0;
};

Latency summarise(std::vector<double>& ms) {
  Latency l;
  if (ms.empty()) return l;
  std::sort(ms.begin(), ms.end());
  l.frames = static_cast<long>(ms.size());
  l.p50_ms = ms[ms.size() / 2];
  l.p99_ms = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  double sum = 0;
  for (double v : ms) sum += v;
  l.mean_ms = sum / static_cast<double>(ms.size());
  return l;
}

ordered_json latency_json(const Latency& l) {
  return {{"p50_ms", l.p50_ms}, {"p99_ms", l.p99_ms}, {"mean_ms", l.mean_ms}, {"frames", l.frames}};
}

struct Config {
  const char* name;
  MoeOptions options;
};

// Single-thread streaming read of a buffer of `bytes`, best of a few passes, GB/s.
double read_bandwidth_gbs(size_t bytes, int passes) {
  const size_t count = bytes / sizeof(uint64_t);
  std::vector<uint64_t> buffer(count);
  for (size_t i = 0; i < count; ++i) buffer[i] = i;
  double best = 0;
  uint64_t sink = 0;
  for (int pass = 0; pass < passes; ++pass) {
    const Clock::time_point start = Clock::now();
    uint64_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    for (size_t i = 0; i + 4 <= count; i += 4) {
      s0 += buffer[i];
      s1 += buffer[i + 1];
      s2 += buffer[i + 2];
      s3 += buffer[i + 3];
    }
    const double seconds = seconds_since(start);
    sink += s0 + s1 + s2 + s3;
    best = std::max(best, static_cast<double>(count * sizeof(uint64_t)) / seconds / 1e9);
  }
  if (sink == 42) std::printf(" ");  // keeps the sums alive
  return best;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  if (!(in >> one >> five >> fifteen)) return "unknown";
  return one + " " + five + " " + fifteen;
}

// One thread's batch network alone on `n` columns of the recorded inputs (cycled), columns per
// second, best of a few calls: the crowd's network part on the same inputs for every
// configuration (the crowd itself steps each configuration's own closed-loop motion, whose
// controller work and gates differ).
double batch_columns_per_second(const RuntimeModel& model, const MoeOptions& options,
                                const std::vector<Eigen::VectorXf>& inputs, int n) {
  if (inputs.empty() || n < 1) return 0.0;
  MoeBatchNetwork network(model, options, n);
  Eigen::MatrixXf x(network.input_size(), n), y(network.output_size(), n);
  for (int j = 0; j < n; ++j) x.col(j) = inputs[static_cast<size_t>(j) % inputs.size()];
  double best = 1e300;
  for (int pass = 0; pass < 5; ++pass) {
    const Clock::time_point t = Clock::now();
    network.predict_batch(x, y);
    best = std::min(best, seconds_since(t));
  }
  return static_cast<double>(n) / best;
}

// (d) Each configuration against float32: the network's outputs on the inputs the float32
// walk recorded, in units of the output deviation (the network's normalised outputs), and the
// whole walk (its own closed loop, from the same start with the same keys) against the float32
// walk's joint positions.

double largest_position_difference(const GlobalPose& a, const GlobalPose& b) {
  double worst = 0.0;
  for (size_t j = 0; j < a.positions.size(); ++j) {
    worst = std::max(worst, (a.positions[j] - b.positions[j]).norm());
  }
  return worst;
}

ordered_json print_accuracy(const RuntimeModel& model, const Walk& walk,
                            const std::vector<Config>& configs,
                            const std::vector<Eigen::VectorXf>& inputs, int walk_frames) {
  fmt::print(
      "\n(d) against float32: network outputs on {} recorded walk inputs (normalised units), "
      "and a {}-frame walk (joint positions)\n",
      inputs.size(), walk_frames);
  fmt::print("{:<18} {:>11} {:>11} {:>11} {:>9}   {:>14} {:>14}\n", "weights", "NMSE", "RMS error",
             "max error", "experts", "walk max (cm)", "walk mean (cm)");
  const Eigen::ArrayXf deviation = model.weights.output_std.array();
  MoeNetwork reference(model);
  std::vector<Eigen::VectorXf> expected;
  for (const Eigen::VectorXf& x : inputs) {
    Eigen::VectorXf y(reference.output_size());
    reference.predict(x, y);
    expected.push_back(y);
  }
  ordered_json rows = ordered_json::array();
  for (const Config& config : configs) {
    if (config.options.weights == WeightPrecision::kFloat32 && config.options.skip_gate_below == 0)
      continue;
    MoeNetwork network(model, config.options);
    Eigen::VectorXf y(network.output_size());
    double squared = 0.0, largest = 0.0, experts = 0.0;
    for (size_t i = 0; i < inputs.size(); ++i) {
      network.predict(inputs[i], y);
      const Eigen::ArrayXf e = (y - expected[i]).array() / deviation;
      squared += static_cast<double>(e.square().sum());
      largest = std::max(largest, static_cast<double>(e.abs().maxCoeff()));
      experts += network.active_experts();
    }
    const double count = static_cast<double>(inputs.size()) * static_cast<double>(y.size());
    const double nmse = inputs.empty() ? 0.0 : squared / count;
    experts /= std::max<double>(1.0, static_cast<double>(inputs.size()));

    ControllerOptions options;
    options.network = config.options;
    InBetweeningController a(model), b(model, options);
    walk.start(a, 0);
    walk.start(b, 0);
    double worst = 0.0, sum = 0.0;
    for (int f = 0; f < walk_frames; ++f) {
      walk.retarget(a);
      walk.retarget(b);
      a.step();
      b.step();
      const double d = largest_position_difference(a.pose(), b.pose());
      worst = std::max(worst, d);
      sum += d;
    }
    const double mean = sum / walk_frames;
    fmt::print("{:<18} {:>11.3e} {:>11.3e} {:>11.3e} {:>9.2f}   {:>14.3f} {:>14.3f}\n", config.name,
               nmse, std::sqrt(nmse), largest, experts, worst * 100.0, mean * 100.0);
    rows.push_back({{"weights", config.name},
                    {"nmse", nmse},
                    {"max_abs_error", largest},
                    {"mean_active_experts", experts},
                    {"walk_frames", walk_frames},
                    {"walk_max_position_difference_m", worst},
                    {"walk_mean_largest_position_difference_m", mean}});
  }
  return rows;
}

void run_bench(const BenchOptions& opt) {
  RuntimeModel model;
  std::string source;
  if (opt.paper_size) {
    model = paper_size_model();
    source = "random paper-size model";
  } else {
    std::string error;
    if (!read_model(opt.model_path, &model, &error)) throw Error(error);
    source = opt.model_path;
  }
  if (!(opt.seconds > 0)) throw Error("--seconds must be positive");
  if (opt.threads < 1) throw Error("--threads must be at least 1");
  const Walk walk(model);
  const std::vector<Config> configs = {
      {"float32", MoeOptions{}},
      {"float32 skip 0.05", MoeOptions{.skip_gate_below = 0.05f}},
      {"fp16", MoeOptions{.weights = WeightPrecision::kFloat16}},
      {"fp16 skip 0.05",
       MoeOptions{.skip_gate_below = 0.05f, .weights = WeightPrecision::kFloat16}},
      {"bf16", MoeOptions{.weights = WeightPrecision::kBFloat16}},
      {"bf16 skip 0.05",
       MoeOptions{.skip_gate_below = 0.05f, .weights = WeightPrecision::kBFloat16}},
      {"int8", MoeOptions{.weights = WeightPrecision::kInt8}},
      {"int8 skip 0.02", MoeOptions{.skip_gate_below = 0.02f, .weights = WeightPrecision::kInt8}},
      {"int8 skip 0.05", MoeOptions{.skip_gate_below = 0.05f, .weights = WeightPrecision::kInt8}},
      {"int8 skip 0.1", MoeOptions{.skip_gate_below = 0.1f, .weights = WeightPrecision::kInt8}},
  };
  const std::string load_before = load_average();
  // Main memory (a buffer larger than most caches) and a buffer of the float32 weights' size,
  // read again and again as the network reads its weights every frame (it may stay in a large
  // last-level cache): the latter is the limit a frame's weight stream meets.
  const double bandwidth = read_bandwidth_gbs(size_t{256} << 20, 4);
  size_t weight_bytes = 0;
  for (const DenseLayer& layer : model.weights.gating) {
    weight_bytes += static_cast<size_t>(layer.weight.size()) * sizeof(float);
  }
  for (const ExpertLayer& layer : model.weights.main) {
    for (const DenseLayer& e : layer.experts) {
      weight_bytes += static_cast<size_t>(e.weight.size()) * sizeof(float);
    }
  }
  const double weight_bandwidth = read_bandwidth_gbs(weight_bytes, 20);
  const FeatureLayout layout(model.dims);
  fmt::print("model: {} ({} experts, {} inputs, {} outputs)\n", source, model.weights.experts(),
             layout.input_size(), layout.output_size());
  fmt::print("load average: {}\n", load_before);
  fmt::print("memory bandwidth (one thread, streaming read of 256 MB): {:.1f} GB/s\n", bandwidth);
  fmt::print("weight-set bandwidth (one thread, repeated read of {:.1f} MB): {:.1f} GB/s\n",
             static_cast<double>(weight_bytes) / 1e6, weight_bandwidth);
  fmt::print("BW limit below = MB/frame / weight-set bandwidth\n");
  fmt::print("\n(a) one character, one thread, per frame\n");
  fmt::print("{:<18} {:>9} {:>9} {:>9}   {:>9} {:>9}   {:>8} {:>9}  {}\n", "weights", "step p50",
             "p99", "mean", "net p50", "net mean", "MB/frame", "BW limit", "kernel");
  ordered_json latency = ordered_json::array();
  std::string fastest;
  double fastest_p50 = 1e300;
  // Full steps, one configuration after the other (each its own walk).
  std::vector<Latency> step_latency;
  std::vector<Eigen::VectorXf> recorded;  // the float32 walk's network inputs
  for (const Config& config : configs) {
    ControllerOptions options;
    options.network = config.options;
    InBetweeningController controller(model, options);
    walk.start(controller, 0);
    std::vector<double> steps;
    std::vector<Eigen::VectorXf> inputs;
    const Clock::time_point begin = Clock::now();
    while (seconds_since(begin) < opt.seconds || steps.size() < 20) {
      walk.retarget(controller);
      const Clock::time_point t = Clock::now();
      controller.step();
      steps.push_back(seconds_since(t) * 1e3);
      if (inputs.size() < 256 && steps.size() % 3 == 0) {
        // The input this step's network pass read.
        inputs.push_back(controller.input());
      }
    }
    step_latency.push_back(summarise(steps));
    if (recorded.empty()) recorded = inputs;
  }
  // The network alone on the float32 walk's inputs (every configuration's walk is its own closed
  // loop, and where they drift apart the gates, and so the experts a frame runs, differ), one
  // configuration after the other: a frame meets the weights its predecessor left in the caches,
  // as in a game that runs one configuration.
  std::vector<std::unique_ptr<MoeNetwork>> networks;
  std::vector<std::vector<double>> passes(configs.size());
  std::vector<double> bytes(configs.size(), 0.0);
  for (size_t c = 0; c < configs.size(); ++c) {
    networks.push_back(std::make_unique<MoeNetwork>(model, configs[c].options));
    MoeNetwork& network = *networks.back();
    Eigen::VectorXf y(network.output_size());
    const Clock::time_point net_begin = Clock::now();
    for (size_t i = 0; seconds_since(net_begin) < opt.seconds || passes[c].size() < 20; ++i) {
      const Clock::time_point t = Clock::now();
      network.predict(recorded[i % recorded.size()], y);
      passes[c].push_back(seconds_since(t) * 1e3);
      bytes[c] += static_cast<double>(network.streamed_weight_bytes());
    }
  }
  for (size_t c = 0; c < configs.size(); ++c) {
    const Config& config = configs[c];
    const Latency& step = step_latency[c];
    const MoeNetwork& network = *networks[c];
    const double mb = bytes[c] / static_cast<double>(passes[c].size()) / 1e6;
    const Latency net = summarise(passes[c]);
    const double limit_ms = mb / weight_bandwidth;
    fmt::print(
        "{:<18} {:>6.3f} ms {:>6.3f} ms {:>6.3f} ms   {:>6.3f} ms {:>6.3f} ms   {:>8.2f} "
        "{:>6.3f} ms  {}\n",
        config.name, step.p50_ms, step.p99_ms, step.mean_ms, net.p50_ms, net.mean_ms, mb, limit_ms,
        network.kernel_name());
    if (step.p50_ms < fastest_p50) {
      fastest_p50 = step.p50_ms;
      fastest = config.name;
    }
    latency.push_back({{"weights", config.name},
                       {"kernel", network.kernel_name()},
                       {"step", latency_json(step)},
                       {"network", latency_json(net)},
                       {"weight_mb_per_frame", mb},
                       {"bandwidth_limit_ms", limit_ms},
                       {"dram_limit_ms", mb / bandwidth}});
  }

  fmt::print("\n(b) crowd throughput, {} thread{}\n", opt.threads, opt.threads == 1 ? "" : "s");
  fmt::print("{:<18} {:>10} {:>12} {:>18} {:>12} {:>18} {:>14}\n", "weights", "characters",
             "steps/s", "characters_at_30hz", "ms per step", "unloaded estimate", "net columns/s");
  std::vector<int> sizes = opt.characters;
  if (sizes.empty()) sizes = {16, 64, 300};
  ordered_json throughput = ordered_json::array();
  std::string most;
  double most_at_30hz = -1;
  for (const Config& config : configs) {
    if (config.options.skip_gate_below == 0.0f &&
        config.options.weights != WeightPrecision::kFloat32 &&
        config.options.weights != WeightPrecision::kInt8)
      continue;
    for (int n : sizes) {
      CrowdOptions options;
      options.controller.network = config.options;
      options.threads = opt.threads;
      Crowd crowd(model, n, options);
      for (int i = 0; i < n; ++i) walk.start(crowd.character(i), i);
      double busy = 0, cpu = 0;
      long stepped = 0;
      int rounds = 0;
      const Clock::time_point begin = Clock::now();
      while (seconds_since(begin) < opt.seconds || rounds < 3) {
        for (int i = 0; i < n; ++i) walk.retarget(crowd.character(i));
        const Clock::time_point t = Clock::now();
        const double cpu_start = process_cpu_seconds();
        stepped += crowd.step();
        cpu += process_cpu_seconds() - cpu_start;
        busy += seconds_since(t);
        ++rounds;
      }
      const double rate = static_cast<double>(stepped) / busy;
      const double at_30hz = rate / 30.0;
      // What `threads` cores of their own would give, from the CPU time the steps took.
      const double cpu_rate = static_cast<double>(stepped) / cpu * crowd.threads();
      const double columns = batch_columns_per_second(model, config.options, recorded, n);
      fmt::print("{:<18} {:>10} {:>12.0f} {:>18.0f} {:>9.2f} ms {:>18.0f} {:>14.0f}\n", config.name,
                 n, rate, at_30hz, busy / rounds * 1e3, cpu_rate / 30.0, columns);
      if (at_30hz > most_at_30hz) {
        most_at_30hz = at_30hz;
        most = fmt::format("{}, {} characters", config.name, n);
      }
      throughput.push_back({{"weights", config.name},
                            {"characters", n},
                            {"threads", crowd.threads()},
                            {"steps_per_second", rate},
                            {"characters_at_30hz", at_30hz},
                            {"cpu_seconds", cpu},
                            {"characters_at_30hz_on_idle_cores_estimate", cpu_rate / 30.0},
                            {"step_ms", busy / rounds * 1e3},
                            {"network_columns_per_second_one_thread", columns}});
    }
  }
  // 300 frames (10 s at 30 Hz) for 2 s per measurement, fewer for quick runs.
  const int walk_frames = static_cast<int>(std::clamp(opt.seconds * 150.0, 30.0, 300.0));
  const ordered_json accuracy = print_accuracy(model, walk, configs, recorded, walk_frames);

  const std::string load_after = load_average();
  fmt::print("\nload average after: {}\n", load_after);
  fmt::print("best: step p50 {:.3f} ms ({}); characters at 30 Hz: {:.0f} ({}, {} threads)\n",
             fastest_p50, fastest, most_at_30hz, most, opt.threads);
  fmt::print(
      "targets: p50 <= 0.2 ms per frame (one character, one thread); >= 300 characters at "
      "30 Hz on 2 threads\n");
  if (!opt.json_path.empty()) {
    ordered_json out = {{"model", source},
                        {"experts", model.weights.experts()},
                        {"inputs", layout.input_size()},
                        {"outputs", layout.output_size()},
                        {"load_average_before", load_before},
                        {"load_average_after", load_after},
                        {"memory_bandwidth_gbs", bandwidth},
                        {"weight_set_mb", static_cast<double>(weight_bytes) / 1e6},
                        {"weight_set_bandwidth_gbs", weight_bandwidth},
                        {"seconds_per_measurement", opt.seconds},
                        {"latency", latency},
                        {"throughput", throughput},
                        {"accuracy", accuracy}};
    write_file_atomically(opt.json_path, out.dump(2) + "\n");
  }
}

}  // namespace

void register_bench_command(CLI::App& app) {
  auto opt = std::make_shared<BenchOptions>();
  CLI::App* cmd =
      app.add_subcommand("bench", "Time the runtime: per-frame latency, crowd throughput");
  cmd->footer(
      "Examples:\n"
      "  mib bench --model lafan1.mib --json bench.json\n"
      "  mib bench --paper-size --seconds 2 --characters 150,300 --threads 2");
  CLI::Option* model = cmd->add_option("--model", opt->model_path, "Model file (.mib)");
  CLI::Option* paper = cmd->add_flag("--paper-size", opt->paper_size,
                                     "Time a random model of the paper's size instead");
  model->excludes(paper);
  cmd->add_option("--json", opt->json_path, "Also write the numbers as JSON to this file");
  cmd->add_option("--seconds", opt->seconds, "Seconds per measurement (default 1)");
  cmd->add_option("--characters", opt->characters, "Crowd sizes (default 16,64,300)")
      ->delimiter(',');
  cmd->add_option("--threads", opt->threads, "Crowd threads (default 2)");
  cmd->callback([opt, model, paper] {
    if (model->count() == 0 && paper->count() == 0) {
      throw Error("bench: give --model M or --paper-size");
    }
    run_bench(*opt);
  });
}

}  // namespace mib::cli
