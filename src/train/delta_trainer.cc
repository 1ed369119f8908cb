#include "mib/train/delta_trainer.h"

#include <ATen/Parallel.h>
#include <fmt/core.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/activation.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/dropout.h>
#include <torch/nn/modules/linear.h>
#include <torch/optim/adamw.h>
#include <torch/serialize/archive.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <span>
#include <sstream>

#include "mib/core/delta_window.h"
#include "mib/core/pose_interpolation.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"

namespace mib::train {
namespace {

constexpr const char* kFormat = "mib-delta-checkpoint";
constexpr int64_t kFormatVersion = 1;

// Where a window starts, how long its gap is and how fast it plays its clip.
struct Window {
  int clip = 0;
  int start = 0;  // first context frame
  int length = 0;
  double speed = 1.0;  // source frames per window frame (time warping; 1 without)
};

// A batch as tensors (see fill_batch).
struct Batch {
  torch::Tensor input;    // [B, input_size], raw
  torch::Tensor interp;   // [B, L, P]: the interpolation's encoding of each gap frame
  torch::Tensor truth;    // [B, L, P]
  torch::Tensor weights;  // [B, L, K]: control point weights of each gap frame
  torch::Tensor mask;     // [B, L]: 1 for frames inside the gap
  torch::Tensor offsets;  // [B, J, 3]: local translations of the joints (length units)
};

torch::Tensor to_tensor(const std::vector<float>& values, std::vector<int64_t> sizes) {
  return torch::from_blob(const_cast<float*>(values.data()), sizes, torch::kFloat32).clone();
}

// The frames a window of `length` needs: context, gap and key.
int window_frames(const DeltaWindowShape& shape, int length) {
  return shape.context_frames + length + 1;
}

// `max_warp` > 0: the window plays its clip at a speed drawn log-uniformly in
// [1 / (1 + max_warp), 1 + max_warp] (DeltaTrainOptions::time_warp); 0 draws no speed, so the
// generator's sequence is the one of a run without warping.
Window draw_window(const std::vector<Clip>& clips, const std::vector<double>& cumulative,
                   const DeltaWindowShape& shape, double max_warp, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> lengths(shape.min_length, shape.max_length);
  std::uniform_real_distribution<double> unit(0.0, cumulative.back());
  std::uniform_real_distribution<double> log_speed(-std::log1p(max_warp), std::log1p(max_warp));
  while (true) {
    const int length = lengths(rng);
    const double u = unit(rng);
    const double speed = max_warp > 0.0 ? std::exp(log_speed(rng)) : 1.0;
    const int clip =
        std::min<int>(static_cast<int>(std::upper_bound(cumulative.begin(), cumulative.end(), u) -
                                       cumulative.begin()),
                      static_cast<int>(clips.size()) - 1);
    // The source frames the window spans, its last one included.
    const int span = static_cast<int>(std::ceil((window_frames(shape, length) - 1) * speed - 1e-9));
    const int last_start = clips[static_cast<size_t>(clip)].num_frames() - 1 - span;
    if (last_start < 0) continue;  // this clip is too short for this length; draw again
    std::uniform_int_distribution<int> starts(0, last_start);
    return {clip, starts(rng), length, speed};
  }
}

// The window's poses (context, gap, key) at its speed: between two source frames, their
// interpolation (root lerp, joint slerp).
std::vector<Pose> window_poses(const Clip& clip, const Window& w, const DeltaWindowShape& shape) {
  const int count = window_frames(shape, w.length);
  std::vector<Pose> poses;
  poses.reserve(static_cast<size_t>(count));
  const int last = clip.num_frames() - 1;
  for (int i = 0; i < count; ++i) {
    const double t = w.start + i * w.speed;
    const int below = std::min(static_cast<int>(std::floor(t)), last);
    const double fraction = t - below;
    if (fraction < 1e-9 || below == last) {
      poses.push_back(clip.frames[static_cast<size_t>(below)]);
    } else {
      poses.push_back(interpolate_pose(clip.frames[static_cast<size_t>(below)],
                                       clip.frames[static_cast<size_t>(below + 1)], fraction));
    }
  }
  return poses;
}

// `scored` > 0: at most that many gap frames of each window are scored, drawn without
// replacement from `rng` (an unbiased sample of the loss at a fraction of the cost of long gaps).
Batch fill_batch(const std::vector<Clip>& clips, const std::vector<Window>& windows,
                 const DeltaWindowShape& shape, std::span<const int> parents, int scored,
                 std::mt19937_64& rng) {
  const int b = static_cast<int>(windows.size());
  const int l = scored > 0 ? std::min(scored, shape.max_length) : shape.max_length;
  const int p = shape.pose_size();
  const int k = shape.control_points;
  const int j = shape.num_joints;
  std::vector<float> input(static_cast<size_t>(b) * shape.input_size());
  std::vector<float> interp(static_cast<size_t>(b) * l * p, 0.0f);
  std::vector<float> truth(interp.size(), 0.0f);
  std::vector<float> weights(static_cast<size_t>(b) * l * k, 0.0f);
  std::vector<float> mask(static_cast<size_t>(b) * l, 0.0f);
  std::vector<float> offsets(static_cast<size_t>(b) * j * 3);
  std::vector<double> scratch(static_cast<size_t>(std::max(shape.input_size(), p)));
  std::vector<double> point_weights(static_cast<size_t>(k));
  for (int i = 0; i < b; ++i) {
    const Window& w = windows[static_cast<size_t>(i)];
    const std::vector<Pose> frames = window_poses(clips[static_cast<size_t>(w.clip)], w, shape);
    const std::span<const Pose> context(frames.data(), shape.context_frames);
    const Pose& last = context.back();
    const Pose& key = frames[static_cast<size_t>(shape.context_frames + w.length)];
    encode_window(shape, parents, context, key, w.length, scratch.data());
    std::copy_n(scratch.data(), shape.input_size(),
                input.data() + static_cast<size_t>(i) * shape.input_size());
    const GroundFrame frame = ground_frame_of(last);
    std::vector<int> gap_frames(static_cast<size_t>(w.length));
    for (int f = 1; f <= w.length; ++f) gap_frames[static_cast<size_t>(f - 1)] = f;
    if (w.length > l) {
      std::shuffle(gap_frames.begin(), gap_frames.end(), rng);
      gap_frames.resize(static_cast<size_t>(l));
    }
    for (size_t slot = 0; slot < gap_frames.size(); ++slot) {
      const int f = gap_frames[slot];
      const size_t row = static_cast<size_t>(i) * static_cast<size_t>(l) + slot;
      const Pose between = interpolate_pose(last, key, static_cast<double>(f) / (w.length + 1));
      encode_pose(between, frame, shape.length_unit, scratch.data());
      std::copy_n(scratch.data(), p, interp.data() + row * p);
      encode_pose(frames[static_cast<size_t>(shape.context_frames + f - 1)], frame,
                  shape.length_unit, scratch.data());
      std::copy_n(scratch.data(), p, truth.data() + row * p);
      control_point_weights(k, w.length, f, point_weights.data());
      std::copy_n(point_weights.data(), k, weights.data() + row * k);
      mask[row] = 1.0f;
    }
    for (int joint = 0; joint < j; ++joint) {
      const Vec3 t = last.translations[static_cast<size_t>(joint)] / shape.length_unit;
      for (int a = 0; a < 3; ++a)
        offsets[(static_cast<size_t>(i) * j + joint) * 3 + a] = static_cast<float>(t[a]);
    }
  }
  Batch batch;
  batch.input = to_tensor(input, {b, shape.input_size()});
  batch.interp = to_tensor(interp, {b, l, p});
  batch.truth = to_tensor(truth, {b, l, p});
  batch.weights = to_tensor(weights, {b, l, k});
  batch.mask = to_tensor(mask, {b, l});
  batch.offsets = to_tensor(offsets, {b, j, 3});
  return batch;
}

// DeltaTrainOptions::difference_inputs: raw inputs [B, input_size] (encode_window's layout) ->
// in each block of context + key slots (the poses; the global positions), the last context
// slot, the differences of consecutive context slots, and the key less the last slot; the two
// length numbers as they are. Linear, so it folds into the first layer.
torch::Tensor difference_inputs(const DeltaWindowShape& shape, const torch::Tensor& raw) {
  const int64_t c = shape.context_frames;
  std::vector<torch::Tensor> parts;
  int64_t offset = 0;
  for (const int64_t size : {int64_t{shape.pose_size()}, int64_t{shape.positions_size()}}) {
    if (size == 0) continue;
    auto slot = [&](int64_t i) { return raw.narrow(1, offset + i * size, size); };
    for (int64_t f = 0; f + 1 < c; ++f) parts.push_back(slot(f + 1) - slot(f));
    parts.push_back(slot(c - 1));
    parts.push_back(slot(c) - slot(c - 1));
    offset += (c + 1) * size;
  }
  parts.push_back(raw.narrow(1, offset, raw.size(1) - offset));
  return torch::cat(parts, 1);
}

// [..., 6] -> [..., 3, 3]: Gram-Schmidt, the columns a, b, a x b (core/delta_window.cc's read_6d).
torch::Tensor matrices_of(const torch::Tensor& six) {
  auto unit = [](const torch::Tensor& v) {
    return v / torch::clamp_min(v.norm(2, {-1}, true), 1e-8);
  };
  const torch::Tensor a = unit(six.narrow(-1, 0, 3));
  torch::Tensor b = six.narrow(-1, 3, 3);
  b = unit(b - (a * b).sum(-1, true) * a);
  return torch::stack({a, b, torch::cross(a, b, -1)}, -1);
}

// Global positions [B, L, J, 3] and rotation matrices [B, L, J, 3, 3] of encoded poses
// [B, L, P] in the ground frame.
void forward_kinematics(const torch::Tensor& features, const torch::Tensor& offsets,
                        const std::vector<int>& parents, torch::Tensor* positions,
                        torch::Tensor* rotations) {
  const int64_t b = features.size(0), l = features.size(1);
  const int j = static_cast<int>(parents.size());
  const torch::Tensor local = matrices_of(features.narrow(-1, 3, 6 * j).reshape({b, l, j, 6}));
  std::vector<torch::Tensor> global_rotation(static_cast<size_t>(j));
  std::vector<torch::Tensor> global_position(static_cast<size_t>(j));
  global_rotation[0] = local.select(2, 0);
  global_position[0] = features.narrow(-1, 0, 3);
  for (int joint = 1; joint < j; ++joint) {
    const size_t parent = static_cast<size_t>(parents[static_cast<size_t>(joint)]);
    const torch::Tensor offset = offsets.select(1, joint).unsqueeze(1).unsqueeze(-1);  // [B,1,3,1]
    global_position[static_cast<size_t>(joint)] =
        global_position[parent] + torch::matmul(global_rotation[parent], offset).squeeze(-1);
    global_rotation[static_cast<size_t>(joint)] =
        torch::matmul(global_rotation[parent], local.select(2, joint));
  }
  *positions = torch::stack(global_position, 2);
  *rotations = torch::stack(global_rotation, 2);
}

torch::nn::Sequential make_network(const DeltaWindowShape& shape, const std::vector<int>& hidden,
                                   double dropout) {
  torch::nn::Sequential network;
  int64_t width = shape.input_size();
  for (const int h : hidden) {
    network->push_back(torch::nn::Linear(width, h));
    network->push_back(torch::nn::ELU());
    // Identity in eval mode, so the exported layers are the trained ones as they are.
    if (dropout > 0.0) network->push_back(torch::nn::Dropout(dropout));
    width = h;
  }
  torch::nn::Linear last(width, shape.output_size());
  // Zero corrections at first: the untrained network is the interpolation.
  torch::NoGradGuard no_grad;
  last->weight.zero_();
  last->bias.zero_();
  network->push_back(last);
  return network;
}

std::vector<torch::nn::Linear> linear_layers(const torch::nn::Sequential& network) {
  std::vector<torch::nn::Linear> layers;
  for (const auto& module : network->children()) {
    if (auto linear = std::dynamic_pointer_cast<torch::nn::LinearImpl>(module)) {
      layers.emplace_back(linear);
    }
  }
  return layers;
}

std::string options_key(const DeltaTrainOptions& o) {
  std::string hidden;
  for (const int h : o.hidden) hidden += std::to_string(h) + ",";
  // Options added later appear only when set, so the key of an older run stays what it was.
  std::string added;
  if (o.scored_frames > 0) added += fmt::format(" scored {}", o.scored_frames);
  if (o.dropout > 0.0) added += fmt::format(" dropout {}", o.dropout);
  if (o.input_noise > 0.0) added += fmt::format(" noise {}", o.input_noise);
  if (o.difference_inputs) added += " differences";
  if (o.time_warp > 0.0) added += fmt::format(" warp {}", o.time_warp);
  if (o.global_positions) added += " positions";
  if (o.weight_average > 0.0) added += fmt::format(" average {}", o.weight_average);
  if (o.rotation_weight != 1.0) added += fmt::format(" rotation {}", o.rotation_weight);
  return fmt::format(
      "context {} points {} lengths {}-{} hidden {} steps {} batch {} lr {} warmup {} wd {} "
      "validation {}/{} seed {}{}",
      o.context_frames, o.control_points, o.min_length, o.max_length, hidden, o.steps, o.batch,
      o.learning_rate, o.warmup_steps, o.weight_decay, o.validation_windows, o.validate_every,
      o.seed, added);
}

// What identifies the data: clip count, frame counts, and a few numbers of the poses.
std::string data_fingerprint(const std::vector<Clip>& train, const std::vector<Clip>& validation) {
  double sum = 0.0;
  long long frames = 0;
  for (const std::vector<Clip>* set : {&train, &validation}) {
    for (const Clip& clip : *set) {
      frames += clip.num_frames();
      for (int f = 0; f < clip.num_frames(); f += 97)
        sum += clip.frames[static_cast<size_t>(f)].translations[0].sum();
    }
  }
  return fmt::format("{} + {} clips, {} frames, {:.6e}", train.size(), validation.size(), frames,
                     sum);
}

}  // namespace

std::string DeltaTrainOptions::validate() const {
  if (context_frames < 1 || context_frames > 120) return "context frames must be 1 to 120";
  if (control_points < 1 || control_points > 240) return "control points must be 1 to 240";
  if (min_length < 1 || max_length < min_length || max_length > 1000)
    return "gap lengths must satisfy 1 <= min <= max <= 1000";
  if (hidden.empty() || hidden.size() > 16) return "give 1 to 16 hidden layers";
  for (const int h : hidden) {
    if (h < 1 || h > 16384) return "hidden layer widths must be 1 to 16384";
  }
  if (steps < 1) return "steps must be at least 1";
  if (batch < 1 || batch > 65536) return "batch must be 1 to 65536";
  if (!(learning_rate > 0.0) || !(learning_rate < 1.0)) return "learning rate must be in (0, 1)";
  if (warmup_steps < 0) return "warm-up steps must not be negative";
  if (!(weight_decay >= 0.0)) return "weight decay must not be negative";
  if (validation_windows < 0) return "validation windows must not be negative";
  if (validate_every < 1) return "validate every must be at least 1";
  if (threads < 1) return "threads must be at least 1";
  if (scored_frames < 0) return "scored frames must not be negative";
  if (!(dropout >= 0.0) || !(dropout < 1.0)) return "dropout must be in [0, 1)";
  if (!(input_noise >= 0.0) || !(input_noise <= 10.0)) return "input noise must be 0 to 10";
  if (!(time_warp >= 0.0) || !(time_warp <= 1.0)) return "time warp must be 0 to 1";
  if (!(weight_average >= 0.0) || !(weight_average < 1.0))
    return "weight average decay must be in [0, 1)";
  if (!(rotation_weight >= 0.0) || !(rotation_weight <= 100.0))
    return "rotation weight must be 0 to 100";
  return {};
}

struct DeltaTrainer::State {
  DeltaTrainOptions options;
  DeltaWindowShape shape;
  std::vector<Clip> train, validation;
  std::vector<int> parents;
  std::vector<std::string> joint_names;
  std::vector<double> train_cumulative;
  std::string fingerprint;
  std::vector<float> input_mean, input_std, output_scale;
  torch::Tensor input_mean_t, input_std_t, output_scale_t;
  torch::nn::Sequential network{nullptr};
  std::unique_ptr<torch::optim::AdamW> optimizer;
  std::vector<Batch> validation_batches;
  long long step = 0;
  double loss_sum = 0.0;
  long long loss_count = 0;
  double best_validation = std::numeric_limits<double>::quiet_NaN();
  std::vector<torch::Tensor> best_parameters;  // copies, empty before the first validation
  // The moving average of the weights (layer after layer, weight then bias); empty without
  // weight averaging.
  std::vector<torch::Tensor> averaged;

  double learning_rate_at(long long s) const {
    const double warm =
        options.warmup_steps > 0
            ? std::min(1.0, static_cast<double>(s + 1) / static_cast<double>(options.warmup_steps))
            : 1.0;
    const double progress = static_cast<double>(s) / static_cast<double>(options.steps);
    return options.learning_rate * warm * 0.5 * (1.0 + std::cos(M_PI * progress));
  }

  // `noise` > 0: Gaussian noise of that deviation on the normalised inputs (training only).
  // The network's input before normalisation.
  torch::Tensor network_input(const torch::Tensor& raw) const {
    return options.difference_inputs ? difference_inputs(shape, raw) : raw;
  }

  torch::Tensor loss_of(const Batch& batch, double noise = 0.0) {
    torch::Tensor x = (network_input(batch.input) - input_mean_t) / input_std_t;
    if (noise > 0.0) x = x + noise * torch::randn_like(x);
    const int64_t b = batch.input.size(0);
    const torch::Tensor points = (network->forward(x) * output_scale_t)
                                     .reshape({b, shape.control_points, shape.pose_size()});
    const torch::Tensor predicted = batch.interp + torch::matmul(batch.weights, points);
    torch::Tensor p_pos, p_rot, t_pos, t_rot;
    forward_kinematics(predicted, batch.offsets, parents, &p_pos, &p_rot);
    {
      torch::NoGradGuard no_grad;
      forward_kinematics(batch.truth, batch.offsets, parents, &t_pos, &t_rot);
    }
    const torch::Tensor mask = batch.mask.unsqueeze(-1).unsqueeze(-1);  // [B, L, 1, 1]
    const double frames = std::max(1.0, batch.mask.sum().item<double>());
    const double per_frame = static_cast<double>(shape.num_joints);
    const torch::Tensor position =
        ((p_pos - t_pos).abs() * mask).sum() / (frames * per_frame * 3.0);
    const torch::Tensor rotation =
        ((p_rot - t_rot).narrow(-1, 0, 2).abs() * mask.unsqueeze(-1)).sum() /
        (frames * per_frame * 6.0);
    return position + options.rotation_weight * rotation;
  }

  // The validation loss of the weights that are exported: the averaged ones with weight
  // averaging (swapped into the network for the time and swapped back after).
  double validation_loss() {
    if (validation_batches.empty()) return std::numeric_limits<double>::quiet_NaN();
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> trained;
    if (!averaged.empty()) {
      trained = parameter_copies();
      load_parameters(averaged);
    }
    double sum = 0.0, count = 0.0;
    for (const Batch& batch : validation_batches) {
      const double n = static_cast<double>(batch.input.size(0));
      sum += loss_of(batch).item<double>() * n;
      count += n;
    }
    if (!trained.empty()) load_parameters(trained);
    return sum / count;
  }

  void update_average() {
    if (averaged.empty()) return;
    torch::NoGradGuard no_grad;
    const double decay = std::min(options.weight_average, (1.0 + static_cast<double>(step)) /
                                                              (10.0 + static_cast<double>(step)));
    size_t i = 0;
    for (const torch::nn::Linear& layer : linear_layers(network)) {
      for (const torch::Tensor* p : {&layer->weight, &layer->bias})
        averaged[i++].mul_(decay).add_(p->detach(), 1.0 - decay);
    }
  }

  void load_parameters(const std::vector<torch::Tensor>& values) {
    torch::NoGradGuard no_grad;
    size_t i = 0;
    for (const torch::nn::Linear& layer : linear_layers(network)) {
      layer->weight.copy_(values[i++]);
      layer->bias.copy_(values[i++]);
    }
  }

  // What current_model() exports and a validation keeps as the best.
  std::vector<torch::Tensor> exported_parameters() const {
    if (averaged.empty()) return parameter_copies();
    std::vector<torch::Tensor> copies;
    for (const torch::Tensor& t : averaged) copies.push_back(t.clone());
    return copies;
  }

  DeltaModel model_from(const std::vector<torch::Tensor>& parameters) const {
    DeltaModel model;
    model.shape = shape;
    model.joint_names = joint_names;
    model.parents = parents;
    DeltaNetwork exported_network;
    exported_network.input_mean = Eigen::Map<const Eigen::VectorXf>(
        input_mean.data(), static_cast<Eigen::Index>(input_mean.size()));
    exported_network.input_std = Eigen::Map<const Eigen::VectorXf>(
        input_std.data(), static_cast<Eigen::Index>(input_std.size()));
    std::vector<torch::Tensor> exported = parameters;
    if (options.difference_inputs && exported.size() >= 2) {
      // W ((D x - m) / s) + b = (W diag(1/s) D) x + (b - W (m / s)): the model file reads the
      // raw input, with the normalisation an identity.
      torch::NoGradGuard no_grad;
      const int64_t n = shape.input_size();
      const torch::Tensor scaled = exported[0] / input_std_t.unsqueeze(0);
      const torch::Tensor d_transposed = difference_inputs(shape, torch::eye(n));  // D^T
      exported[1] = exported[1] - torch::matmul(scaled, input_mean_t);
      exported[0] = torch::matmul(scaled, d_transposed.t());
      exported_network.input_mean = Eigen::VectorXf::Zero(n);
      exported_network.input_std = Eigen::VectorXf::Ones(n);
    }
    exported_network.output_scale = Eigen::Map<const Eigen::VectorXf>(
        output_scale.data(), static_cast<Eigen::Index>(output_scale.size()));
    for (size_t i = 0; i + 1 < exported.size(); i += 2) {
      const torch::Tensor w = exported[i].contiguous();
      const torch::Tensor bias = exported[i + 1].contiguous();
      DenseLayer layer;
      layer.weight =
          Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              w.data_ptr<float>(), w.size(0), w.size(1));
      layer.bias = Eigen::Map<const Eigen::VectorXf>(bias.data_ptr<float>(), bias.size(0));
      exported_network.layers.push_back(std::move(layer));
    }
    model.networks.push_back(std::move(exported_network));
    nlohmann::json meta;
    meta["trainer"] = "mib train-delta";
    meta["options"] = options_key(options);
    meta["steps_done"] = step;
    meta["samples_seen"] = step * static_cast<long long>(options.batch);
    meta["data"] = fingerprint;
    if (std::isfinite(best_validation)) meta["best_validation_loss"] = best_validation;
    model.metadata_json = meta.dump();
    return model;
  }

  std::vector<torch::Tensor> parameter_copies() const {
    std::vector<torch::Tensor> copies;
    for (const torch::nn::Linear& layer : linear_layers(network)) {
      copies.push_back(layer->weight.detach().clone());
      copies.push_back(layer->bias.detach().clone());
    }
    return copies;
  }
};

DeltaTrainer::DeltaTrainer(const DeltaTrainOptions& options, std::vector<Clip> train,
                           std::vector<Clip> validation)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  if (std::string e = options.validate(); !e.empty()) throw Error("train-delta: " + e);
  if (train.empty()) throw Error("train-delta: no training clips");
  s.options = options;
  at::set_num_threads(options.threads);
  torch::manual_seed(options.seed);
  const Skeleton& skeleton = train.front().skeleton;
  // Each window's forward kinematics uses its own joint translations, so the clips need the same
  // joints and hierarchy, not the same offsets.
  for (const std::vector<Clip>* set : {&train, &validation}) {
    for (const Clip& clip : *set) {
      bool same = clip.skeleton.num_joints() == skeleton.num_joints();
      for (int j = 0; same && j < skeleton.num_joints(); ++j) {
        same = clip.skeleton.joint(j).name == skeleton.joint(j).name &&
               clip.skeleton.joint(j).parent == skeleton.joint(j).parent;
      }
      if (!same)
        throw Error("train-delta: the clips do not share one skeleton (joints and parents)");
    }
  }
  for (const Joint& joint : skeleton.joints()) {
    s.joint_names.push_back(joint.name);
    s.parents.push_back(joint.parent);
  }
  s.shape.num_joints = skeleton.num_joints();
  s.shape.context_frames = options.context_frames;
  s.shape.control_points = options.control_points;
  s.shape.min_length = options.min_length;
  s.shape.max_length = options.max_length;
  s.shape.global_positions = options.global_positions;
  // The length unit: the mean root height over the training frames.
  double height = 0.0;
  long long frames = 0;
  for (const Clip& clip : train) {
    for (const Pose& pose : clip.frames) height += pose.translations[0].y();
    frames += clip.num_frames();
  }
  const double mean_height = frames > 0 ? height / static_cast<double>(frames) : 0.0;
  s.shape.length_unit = mean_height > 1e-6 ? mean_height : 1.0;
  double total = 0.0;
  for (const Clip& clip : train) {
    total += std::max(0, clip.num_frames() - window_frames(s.shape, options.min_length) + 1);
    s.train_cumulative.push_back(total);
  }
  if (!(total > 0.0)) {
    throw Error(fmt::format("train-delta: no training clip has the {} frames a window needs",
                            window_frames(s.shape, options.min_length)));
  }
  s.train = std::move(train);
  s.validation = std::move(validation);
  s.fingerprint = data_fingerprint(s.train, s.validation);

  // Normalisation from windows drawn with their own generator.
  {
    std::mt19937_64 rng(options.seed ^ 0x5eed5eedULL);
    std::vector<Window> windows;
    for (int i = 0; i < 8192; ++i)
      windows.push_back(draw_window(s.train, s.train_cumulative, s.shape, 0.0, rng));
    const Batch batch = fill_batch(s.train, windows, s.shape, s.parents, 0, rng);
    const torch::Tensor input = s.network_input(batch.input);
    const torch::Tensor mean = input.mean(0);
    torch::Tensor std = input.std(0);
    std = torch::where(std < 1e-4, torch::ones_like(std), std);
    const torch::Tensor mask = batch.mask.unsqueeze(-1);
    const torch::Tensor residual = (batch.truth - batch.interp) * mask;
    const double count = batch.mask.sum().item<double>();
    torch::Tensor scale = (residual.pow(2).sum(std::vector<int64_t>{0, 1}) / count).sqrt();
    scale = torch::clamp_min(scale, 1e-3).repeat({options.control_points});
    auto to_vector = [](const torch::Tensor& t) {
      const torch::Tensor c = t.contiguous();
      return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    };
    s.input_mean = to_vector(mean);
    s.input_std = to_vector(std);
    s.output_scale = to_vector(scale);
    s.input_mean_t = mean;
    s.input_std_t = std;
    s.output_scale_t = scale;
  }
  if (!s.validation.empty() && options.validation_windows > 0) {
    std::vector<double> cumulative;
    double sum = 0.0;
    for (const Clip& clip : s.validation) {
      sum += std::max(0, clip.num_frames() - window_frames(s.shape, options.min_length) + 1);
      cumulative.push_back(sum);
    }
    if (sum > 0.0) {
      std::mt19937_64 rng(options.seed ^ 0xa11da7e5ULL);
      std::vector<Window> windows;
      for (int i = 0; i < options.validation_windows; ++i) {
        windows.push_back(draw_window(s.validation, cumulative, s.shape, 0.0, rng));
        if (static_cast<int>(windows.size()) == 256 || i + 1 == options.validation_windows) {
          s.validation_batches.push_back(
              fill_batch(s.validation, windows, s.shape, s.parents, options.scored_frames, rng));
          windows.clear();
        }
      }
    }
  }
  s.network = make_network(s.shape, options.hidden, options.dropout);
  if (options.weight_average > 0.0) s.averaged = s.parameter_copies();
  s.optimizer = std::make_unique<torch::optim::AdamW>(
      s.network->parameters(),
      torch::optim::AdamWOptions(options.learning_rate).weight_decay(options.weight_decay));
}

DeltaTrainer::DeltaTrainer(DeltaTrainer&&) noexcept = default;
DeltaTrainer::~DeltaTrainer() = default;

const DeltaTrainOptions& DeltaTrainer::options() const { return state_->options; }
long long DeltaTrainer::steps_done() const { return state_->step; }
double DeltaTrainer::best_validation_loss() const { return state_->best_validation; }

double DeltaTrainer::validation_loss() {
  state_->network->eval();
  const double loss = state_->validation_loss();
  state_->network->train();
  return loss;
}

long long DeltaTrainer::parameter_count() const {
  long long count = 0;
  for (const torch::Tensor& p : state_->network->parameters()) count += p.numel();
  return count;
}

void DeltaTrainer::train(const std::function<bool(const DeltaStepReport&)>& after_step) {
  State& s = *state_;
  at::set_num_threads(s.options.threads);
  s.network->train();
  while (s.step < s.options.steps) {
    std::mt19937_64 rng(s.options.seed * 0x9e3779b97f4a7c15ULL + static_cast<uint64_t>(s.step));
    std::vector<Window> windows;
    windows.reserve(static_cast<size_t>(s.options.batch));
    for (int i = 0; i < s.options.batch; ++i)
      windows.push_back(
          draw_window(s.train, s.train_cumulative, s.shape, s.options.time_warp, rng));
    const Batch batch =
        fill_batch(s.train, windows, s.shape, s.parents, s.options.scored_frames, rng);
    const double rate = s.learning_rate_at(s.step);
    for (auto& group : s.optimizer->param_groups()) {
      static_cast<torch::optim::AdamWOptions&>(group.options()).lr(rate);
    }
    // The dropout masks and the input noise of this step, reproducible on resume.
    torch::manual_seed(s.options.seed * 0x9e3779b97f4a7c15ULL + static_cast<uint64_t>(s.step) +
                       0x2545f4914f6cdd1dULL);
    s.optimizer->zero_grad();
    const torch::Tensor loss = s.loss_of(batch, s.options.input_noise);
    const double value = loss.item<double>();
    if (!std::isfinite(value)) {
      throw Error(fmt::format("train-delta: the loss is {} at step {}; lower --learning-rate",
                              value, s.step + 1));
    }
    loss.backward();
    s.optimizer->step();
    s.update_average();
    ++s.step;
    s.loss_sum += value;
    ++s.loss_count;
    DeltaStepReport report;
    report.step = s.step;
    report.loss = s.loss_sum / static_cast<double>(s.loss_count);
    report.learning_rate = rate;
    report.validation_loss = std::numeric_limits<double>::quiet_NaN();
    if (s.step % s.options.validate_every == 0 || s.step == s.options.steps) {
      s.network->eval();
      const double validation = s.validation_loss();
      s.network->train();
      report.validated = true;
      report.validation_loss = validation;
      // Without validation windows the latest network is the best there is.
      if (s.best_parameters.empty() || !std::isfinite(validation) ||
          !(validation >= s.best_validation)) {
        s.best_validation = validation;
        s.best_parameters = s.exported_parameters();
        report.best = true;
      }
      s.loss_sum = 0.0;
      s.loss_count = 0;
    }
    if (after_step && !after_step(report)) return;
  }
}

DeltaModel DeltaTrainer::current_model() const {
  return state_->model_from(state_->exported_parameters());
}

DeltaModel DeltaTrainer::best_model() const {
  return state_->best_parameters.empty() ? current_model()
                                         : state_->model_from(state_->best_parameters);
}

void DeltaTrainer::save_checkpoint(const std::string& path) const {
  const State& s = *state_;
  std::ostringstream bytes;
  try {
    torch::serialize::OutputArchive archive;
    archive.write("mib_format", c10::IValue(std::string(kFormat)));
    archive.write("mib_format_version", c10::IValue(kFormatVersion));
    archive.write("options", c10::IValue(options_key(s.options)));
    archive.write("data_fingerprint", c10::IValue(s.fingerprint));
    archive.write("step", c10::IValue(static_cast<int64_t>(s.step)));
    archive.write("loss_sum", c10::IValue(s.loss_sum));
    archive.write("loss_count", c10::IValue(static_cast<int64_t>(s.loss_count)));
    archive.write("best_validation", c10::IValue(s.best_validation));
    torch::serialize::OutputArchive network;
    s.network->save(network);
    archive.write("network", network);
    torch::serialize::OutputArchive optimizer;
    s.optimizer->save(optimizer);
    archive.write("optimizer", optimizer);
    for (size_t i = 0; i < s.best_parameters.size(); ++i) {
      archive.write("best_" + std::to_string(i), s.best_parameters[i], true);
    }
    archive.write("best_count", c10::IValue(static_cast<int64_t>(s.best_parameters.size())));
    for (size_t i = 0; i < s.averaged.size(); ++i) {
      archive.write("average_" + std::to_string(i), s.averaged[i], true);
    }
    archive.write("average_count", c10::IValue(static_cast<int64_t>(s.averaged.size())));
    archive.save_to(bytes);
  } catch (const c10::Error& e) {
    throw Error(
        fmt::format("{}: cannot write the checkpoint: {}", path, e.what_without_backtrace()));
  }
  write_file_atomically(path, bytes.str());
}

void DeltaTrainer::resume(const std::string& path) {
  State& s = *state_;
  const std::string not_ours = path + ": not a residual interpolation checkpoint (mib train-delta)";
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const std::exception&) {
    throw Error(not_ours);
  }
  c10::IValue value;
  if (!archive.try_read("mib_format", value) || !value.isString() ||
      value.toStringRef() != kFormat) {
    throw Error(not_ours);
  }
  if (!archive.try_read("mib_format_version", value) || !value.isInt() ||
      value.toInt() != kFormatVersion) {
    throw Error(path + ": a checkpoint of another version of mib train-delta");
  }
  archive.read("options", value);
  if (value.toStringRef() != options_key(s.options)) {
    throw Error(fmt::format("{}: made with other options ({}); this run has {}", path,
                            value.toStringRef(), options_key(s.options)));
  }
  archive.read("data_fingerprint", value);
  if (value.toStringRef() != s.fingerprint) {
    throw Error(fmt::format("{}: made from other data ({}; these files: {})", path,
                            value.toStringRef(), s.fingerprint));
  }
  try {
    archive.read("step", value);
    s.step = value.toInt();
    archive.read("loss_sum", value);
    s.loss_sum = value.toDouble();
    archive.read("loss_count", value);
    s.loss_count = value.toInt();
    archive.read("best_validation", value);
    s.best_validation = value.toDouble();
    torch::serialize::InputArchive network;
    archive.read("network", network);
    s.network->load(network);
    torch::serialize::InputArchive optimizer;
    archive.read("optimizer", optimizer);
    s.optimizer->load(optimizer);
    archive.read("best_count", value);
    s.best_parameters.clear();
    for (int64_t i = 0; i < value.toInt(); ++i) {
      torch::Tensor t;
      archive.read("best_" + std::to_string(i), t, true);
      s.best_parameters.push_back(t);
    }
    // Checkpoints from before weight averaging have no "average_count" (and no average).
    const int64_t averages = archive.try_read("average_count", value) ? value.toInt() : 0;
    if (averages != static_cast<int64_t>(s.averaged.size())) {
      throw Error(fmt::format("{}: damaged checkpoint: {} averaged tensors, {} expected", path,
                              averages, s.averaged.size()));
    }
    for (int64_t i = 0; i < averages; ++i) {
      archive.read("average_" + std::to_string(i), s.averaged[static_cast<size_t>(i)], true);
    }
  } catch (const c10::Error& e) {
    throw Error(fmt::format("{}: damaged checkpoint: {}", path, e.what_without_backtrace()));
  }
}

}  // namespace mib::train
