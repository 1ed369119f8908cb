#include "mib/train/moe_trainer.h"

#include <c10/util/Exception.h>
#include <fmt/core.h>
#include <torch/serialize/archive.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "adamw_restarts.h"
#include "epoch_order.h"
#include "mib/core/crc32.h"
#include "mib/core/posture_residual.h"
#include "mib/offline/bvh.h"
#include "mib/offline/error.h"
#include "mib/offline/file_util.h"
#include "mib/offline/profile_io.h"
#include "mib/train/pae_trainer.h"
#include "mib/train/schedule.h"
#include "moe_module.h"
#include "phase_dropout.h"
#include "phase_jitter.h"
#include "phase_rollout.h"

#ifndef MIB_GIT_COMMIT
#define MIB_GIT_COMMIT ""
#endif

namespace mib::train {
namespace {

constexpr const char* kFormat = "mib-moe-checkpoint";
constexpr int64_t kFormatVersion = 1;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Identifies the data a run trains on: the sample count, the layout, the statistics and the
// sequences. Descriptive header fields (labels, sources, the character) are left out, so a dataset
// rebuilt with the same rows but a richer header still resumes the run.
std::string data_fingerprint(const DatasetReader& data) {
  const DatasetHeader& h = data.header();
  Crc32 crc;
  auto add = [&](const void* bytes, size_t size) { crc.update(bytes, size); };
  const FeatureDims& d = h.dims;
  const int dims[5] = {d.joints, d.contacts, d.phase_channels, d.styles, d.goal_outputs ? 1 : 0};
  add(dims, sizeof dims);
  for (const std::vector<float>* stats :
       {&h.input_mean, &h.input_std, &h.output_mean, &h.output_std}) {
    add(stats->data(), stats->size() * sizeof(float));
  }
  for (const DatasetSequence& q : h.sequences) {
    const long long fields[4] = {q.source, q.mirrored ? 1 : 0, q.first_sample, q.samples};
    add(fields, sizeof fields);
  }
  return fmt::format("{:08x}-{}", crc.value(), data.samples());
}

bool use_gating(const MoeConfig& config, const DatasetHeader& header) {
  const bool has_phases = header.dims.phase_channels > 0;
  if (config.phases == "on" && !has_phases) {
    throw Error(
        "phases \"on\" but the dataset has no phase inputs (P = 0): build it with --phases, or "
        "use phases \"auto\" / \"none\"");
  }
  return config.phases == "on" || (config.phases == "auto" && has_phases);
}

// Held-out sequences: sources (a clip and its mirror share one) in a seeded random order, taken
// until they hold validation_fraction of the samples; at least one source stays for training.
std::vector<char> held_out_sources(const DatasetHeader& header, const MoeConfig& config) {
  int sources = 0;
  for (const DatasetSequence& s : header.sequences) sources = std::max(sources, s.source + 1);
  std::vector<long long> samples(static_cast<size_t>(sources), 0);
  for (const DatasetSequence& s : header.sequences) {
    if (s.source >= 0) samples[static_cast<size_t>(s.source)] += s.samples;
  }
  std::vector<char> held(static_cast<size_t>(sources), 0);
  if (config.validation_fraction <= 0.0 || sources < 2) return held;
  const std::vector<long long> order = epoch_order(sources, sources, mix_seed(config.seed, 1), 0);
  const double target = config.validation_fraction * static_cast<double>(header.samples);
  long long taken = 0;
  for (size_t i = 0; i + 1 < order.size() && static_cast<double>(taken) < target; ++i) {
    held[static_cast<size_t>(order[i])] = 1;
    taken += samples[static_cast<size_t>(order[i])];
  }
  return held;
}

torch::Tensor doubles_tensor(const std::vector<double>& values) {
  return torch::tensor(values, torch::dtype(torch::kFloat64));
}

std::vector<double> tensor_doubles(const torch::Tensor& tensor) {
  if (!tensor.defined() || tensor.numel() == 0) return {};
  const torch::Tensor t = tensor.to(torch::kFloat64).contiguous();
  return std::vector<double>(t.data_ptr<double>(), t.data_ptr<double>() + t.numel());
}

Eigen::MatrixXf to_matrix(const torch::Tensor& tensor) {
  const torch::Tensor t = tensor.detach().to(torch::kFloat32).contiguous();
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(t.data_ptr<float>(), t.size(0), t.size(1));
}

Eigen::VectorXf to_vector(const std::vector<float>& values) {
  return Eigen::Map<const Eigen::VectorXf>(values.data(), static_cast<Eigen::Index>(values.size()));
}

WeightPrecision precision_of(const std::string& name) {
  if (name == "float16") return WeightPrecision::kFloat16;
  if (name == "bfloat16") return WeightPrecision::kBFloat16;
  return WeightPrecision::kFloat32;
}

}  // namespace

struct MoeTrainer::State {
  MoeConfig config;
  const DatasetReader* data = nullptr;
  std::string dataset_path;
  std::string fingerprint;
  // The character when the dataset header does not record it (set_character).
  std::string profile_json, skeleton_bvh;
  bool gated = false;
  int phase_begin = 0, phase_end = 0;      // the phase block of X
  int phase_keys = 0, phase_channels = 0;  // its items, and (sin, cos) pairs per item
  // Y's statistics as the network is trained on: the dataset's, except that with a residual
  // posture the posture block's are those of the change (residual_statistics).
  std::vector<float> output_mean, output_std;
  MoeModule module{nullptr};
  std::unique_ptr<AdamWRestarts> optimizer;
  std::vector<long long> train_ids;       // samples outside the held-out sequences
  std::vector<long long> validation_ids;  // the held-out samples used
  SequenceFrames frames{{}};              // each row's frame in its sequence (phase rollout)
  // Position inside the current epoch (for checkpoints taken between batches).
  int epoch = 0;
  long long batch = 0;
  double loss_sum = 0.0;
  long long samples_done = 0;
  double seconds = 0.0;
  std::vector<MoeEpochReport> history;
};

namespace {

constexpr long long kResidualStatisticsSamples = 200'000;  // evenly spaced over the training set
constexpr double kMinResidualStd = 1e-4;                   // a change that never varies: scale 1

// Copies the rows `ids` into x [n, in] and y [n, out]; with `residual`, y's posture block becomes
// the change from x's (posture_residual.h).
void fill_batch(const DatasetReader& data, const long long* ids, int n, bool residual, float* x,
                float* y) {
  const size_t in = static_cast<size_t>(data.input_size());
  const size_t out = static_cast<size_t>(data.output_size());
  for (int i = 0; i < n; ++i) {
    float* xi = x + static_cast<size_t>(i) * in;
    float* yi = y + static_cast<size_t>(i) * out;
    std::memcpy(xi, data.input_row(ids[i]), in * sizeof(float));
    std::memcpy(yi, data.output_row(ids[i]), out * sizeof(float));
    if (residual) to_posture_residual(data.layout(), {xi, in}, {yi, out});
  }
}

// The mean and standard deviation of the posture change over (a subset of) the training samples,
// in place of the dataset's posture statistics.
void residual_statistics(const DatasetReader& data, const std::vector<long long>& ids,
                         std::vector<float>* mean, std::vector<float>* std_dev) {
  const FeatureBlock& block = data.layout().block(OutputBlock::kPosture);
  const long long total = static_cast<long long>(ids.size());
  const long long count = std::min(total, kResidualStatisticsSamples);
  if (count == 0) return;
  std::vector<double> sum(static_cast<size_t>(block.size()), 0.0);
  std::vector<double> square(sum.size(), 0.0);
  std::vector<float> x(static_cast<size_t>(data.input_size()));
  std::vector<float> y(static_cast<size_t>(data.output_size()));
  for (long long k = 0; k < count; ++k) {
    const long long id = ids[static_cast<size_t>(k * total / count)];
    fill_batch(data, &id, 1, true, x.data(), y.data());
    for (size_t i = 0; i < sum.size(); ++i) {
      const double v = y[static_cast<size_t>(block.offset) + i];
      sum[i] += v;
      square[i] += v * v;
    }
  }
  for (size_t i = 0; i < sum.size(); ++i) {
    const double m = sum[i] / static_cast<double>(count);
    const double variance = std::max(0.0, square[i] / static_cast<double>(count) - m * m);
    const double s = std::sqrt(variance);
    (*mean)[static_cast<size_t>(block.offset) + i] = static_cast<float>(m);
    (*std_dev)[static_cast<size_t>(block.offset) + i] =
        static_cast<float>(s < kMinResidualStd ? 1.0 : s);
  }
}

std::unique_ptr<MoeTrainer::State> make_state(const MoeConfig& config, const DatasetReader& data,
                                              const std::string& dataset_path) {
  if (const std::string problem = validate_config(config); !problem.empty()) {
    throw Error("invalid training config: " + problem);
  }
  const DatasetHeader& header = data.header();
  auto state = std::make_unique<MoeTrainer::State>();
  state->config = config;
  state->data = &data;
  state->dataset_path = dataset_path;
  state->fingerprint = data_fingerprint(data);
  state->gated = use_gating(config, header);
  if (state->gated && config.experts < 2) {
    throw Error("phase-gated experts need experts >= 2 (use phases \"none\" for one)");
  }

  const std::vector<char> held = held_out_sources(header, config);
  std::vector<long long> held_ids;
  for (const DatasetSequence& s : header.sequences) {
    const bool out = s.source >= 0 && held[static_cast<size_t>(s.source)] != 0;
    for (long long i = 0; i < s.samples; ++i) {
      (out ? held_ids : state->train_ids).push_back(s.first_sample + i);
    }
  }
  if (header.sequences.empty()) {
    for (long long i = 0; i < data.samples(); ++i) state->train_ids.push_back(i);
  }
  std::sort(state->train_ids.begin(), state->train_ids.end());
  std::sort(held_ids.begin(), held_ids.end());
  const long long keep =
      std::min<long long>(static_cast<long long>(held_ids.size()), config.max_validation_samples);
  for (long long i = 0; i < keep; ++i) {
    // Evenly spaced, so the subset covers every held-out sequence.
    state->validation_ids.push_back(
        held_ids[static_cast<size_t>(i * static_cast<long long>(held_ids.size()) / keep)]);
  }
  if (state->train_ids.empty()) throw Error("no training samples left after the validation split");
  state->frames = SequenceFrames(header.sequences);

  const FeatureLayout& layout = data.layout();
  MoeShape shape;
  shape.input_size = layout.input_size();
  shape.output_size = layout.output_size();
  const FeatureBlock& phases = layout.block(InputBlock::kPhases);
  state->phase_begin = phases.offset;
  state->phase_end = phases.end();
  state->phase_keys = phases.items;
  state->phase_channels = phases.item_size / 2;
  for (int i = 0; i < layout.input_size(); ++i) {
    const bool phase = i >= phases.offset && i < phases.end();
    if (!phase) shape.main_inputs.push_back(i);
    if (phase && state->gated) shape.gating_inputs.push_back(i);
  }
  shape.experts = state->gated ? config.experts : 1;
  shape.hidden = config.hidden;
  shape.gating_hidden = config.gating_hidden;
  shape.dropout = config.dropout;
  set_torch_threads(config.threads);
  state->output_mean = header.output_mean;
  state->output_std = header.output_std;
  if (config.posture_residual) {
    residual_statistics(data, state->train_ids, &state->output_mean, &state->output_std);
  }
  state->module = MoeModule(shape, header.input_mean, header.input_std, state->output_mean,
                            state->output_std, mix_seed(config.seed, 2));
  state->optimizer = std::make_unique<AdamWRestarts>(state->module->parameters());
  return state;
}

}  // namespace

MoeTrainer::MoeTrainer(std::unique_ptr<State> state) : state_(std::move(state)) {}
MoeTrainer::MoeTrainer(MoeTrainer&&) noexcept = default;
MoeTrainer& MoeTrainer::operator=(MoeTrainer&&) noexcept = default;
MoeTrainer::~MoeTrainer() = default;

MoeTrainer::MoeTrainer(const MoeConfig& config, const DatasetReader& data,
                       const std::string& dataset_path)
    : state_(make_state(config, data, dataset_path)) {}

const MoeConfig& MoeTrainer::config() const { return state_->config; }
void MoeTrainer::set_epochs(int epochs) { state_->config.epochs = std::max(1, epochs); }
void MoeTrainer::set_threads(int threads) {
  state_->config.threads = std::max(1, threads);
  set_torch_threads(state_->config.threads);
}
void MoeTrainer::set_phase_dropout(double share) {
  MoeConfig config = state_->config;
  config.phase_dropout = share;
  if (const std::string problem = validate_config(config); !problem.empty()) throw Error(problem);
  state_->config = config;
}
void MoeTrainer::set_precision(const std::string& precision) {
  MoeConfig config = state_->config;
  config.precision = precision;
  if (const std::string problem = validate_config(config); !problem.empty()) throw Error(problem);
  state_->config = config;
}
void MoeTrainer::set_character(const std::string& profile_json, const std::string& skeleton_bvh) {
  state_->profile_json = profile_json;
  state_->skeleton_bvh = skeleton_bvh;
}
bool MoeTrainer::has_character() const {
  const DatasetHeader& header = state_->data->header();
  return (!header.profile_json.empty() || !state_->profile_json.empty()) &&
         (!header.skeleton_bvh.empty() || !state_->skeleton_bvh.empty());
}
bool MoeTrainer::gated() const { return state_->gated; }
int MoeTrainer::epochs_done() const { return state_->epoch; }
long long MoeTrainer::batches_done_in_epoch() const { return state_->batch; }
long long MoeTrainer::training_samples() const {
  return static_cast<long long>(state_->train_ids.size());
}
long long MoeTrainer::validation_samples() const {
  return static_cast<long long>(state_->validation_ids.size());
}
long long MoeTrainer::samples_per_epoch() const {
  const long long limit = state_->config.max_samples_per_epoch;
  return limit > 0 ? std::min(limit, training_samples()) : training_samples();
}
long long MoeTrainer::batches_per_epoch() const {
  const long long b = state_->config.batch_size;
  return (samples_per_epoch() + b - 1) / b;
}
long long MoeTrainer::parameter_count() const {
  long long count = 0;
  for (const torch::Tensor& p : state_->module->parameters()) count += p.numel();
  return count;
}
const std::vector<MoeEpochReport>& MoeTrainer::history() const { return state_->history; }

namespace {

// Phase rollout (MoeConfig::phase_rollout) of the batch rows `ids`, whose raw inputs are x: for
// the rows chosen, the network steps over the frames before each, as the runtime would, and the
// phases it reaches replace the row's (phase_rollout.h). Rows rolled out equally far back step
// together, one batched forward pass per frame.
void roll_out_phases(MoeTrainer::State& s, int epoch, long long batch,
                     std::span<const long long> ids, float* x) {
  const MoeConfig& config = s.config;
  const std::vector<RolloutRow> rows = phase_rollout_rows(
      config.phase_rollout, config.phase_rollout_steps, config.seed, epoch, batch, ids, s.frames);
  if (rows.empty()) return;
  const DatasetReader& data = *s.data;
  const FeatureLayout& layout = data.layout();
  const size_t in = static_cast<size_t>(data.input_size());
  const size_t out = static_cast<size_t>(data.output_size());
  const double fps = data.header().frame_rate;
  const double dt = 1.0 / fps;
  const int samples_per_key = static_cast<int>(std::lround(fps / 6.0));
  std::vector<RolledPhases> states(rows.size(), RolledPhases(layout, samples_per_key));
  int longest = 0;
  for (const RolloutRow& row : rows) longest = std::max(longest, row.steps);
  torch::Tensor step_x = torch::empty({static_cast<int64_t>(rows.size()), data.input_size()});
  std::vector<float> unused_y(rows.size() * out);
  std::vector<long long> earlier;
  std::vector<size_t> active;
  const torch::NoGradGuard no_grad;
  s.module->eval();
  for (int back = longest; back >= 1; --back) {
    active.clear();
    earlier.clear();
    for (size_t i = 0; i < rows.size(); ++i) {
      if (rows[i].steps < back) continue;
      active.push_back(i);
      earlier.push_back(ids[static_cast<size_t>(rows[i].position)] - back);
    }
    const int m = static_cast<int>(active.size());
    float* step_rows = step_x.data_ptr<float>();
    fill_batch(data, earlier.data(), m, false, step_rows, unused_y.data());
    for (int a = 0; a < m; ++a) {
      float* row = step_rows + static_cast<size_t>(a) * in;
      RolledPhases& state = states[active[static_cast<size_t>(a)]];
      if (back == rows[active[static_cast<size_t>(a)]].steps) {
        state.begin(row);
      } else {
        state.write(row);
      }
    }
    const torch::Tensor y = (s.module->forward(step_x.narrow(0, 0, m)) * s.module->output_std() +
                             s.module->output_mean())
                                .contiguous();
    const float* y_rows = y.data_ptr<float>();
    for (int a = 0; a < m; ++a) {
      states[active[static_cast<size_t>(a)]].step(y_rows + static_cast<size_t>(a) * out, dt);
    }
  }
  s.module->train();
  for (size_t i = 0; i < rows.size(); ++i) {
    states[i].write(x + static_cast<size_t>(rows[i].position) * in);
  }
}

}  // namespace

std::optional<MoeEpochReport> MoeTrainer::train_epoch(
    const std::function<bool(const MoeBatchProgress&)>& after_batch) {
  State& s = *state_;
  const MoeConfig& config = s.config;
  const DatasetReader& data = *s.data;
  const long long count = samples_per_epoch();
  const long long batches = batches_per_epoch();
  const int epoch = s.epoch;
  const std::vector<long long> order = epoch_order(training_samples(), count, config.seed, epoch);
  MoeModule& module = s.module;
  module->train();
  const int batch_size = config.batch_size;
  torch::Tensor x = torch::empty({batch_size, data.input_size()});
  torch::Tensor y = torch::empty({batch_size, data.output_size()});
  std::vector<long long> ids(static_cast<size_t>(batch_size));
  auto started = std::chrono::steady_clock::now();
  double learning_rate = 0.0;
  for (long long b = s.batch; b < batches; ++b) {
    const long long first = b * batch_size;
    const int n = static_cast<int>(std::min<long long>(batch_size, count - first));
    for (int i = 0; i < n; ++i) {
      ids[static_cast<size_t>(i)] =
          s.train_ids[static_cast<size_t>(order[static_cast<size_t>(first + i)])];
    }
    fill_batch(data, ids.data(), n, config.posture_residual, x.data_ptr<float>(),
               y.data_ptr<float>());
    if (s.gated && config.phase_rollout > 0.0) {
      roll_out_phases(s, epoch, b, std::span<const long long>(ids.data(), static_cast<size_t>(n)),
                      x.data_ptr<float>());
    }
    if (s.gated) {
      const PhaseJitter jitter{config.phase_jitter, config.phase_jitter_turn,
                               config.phase_jitter_scale};
      jitter_phase_rows(jitter, config.seed, epoch, b, n, data.input_size(), s.phase_begin,
                        s.phase_keys, s.phase_channels, x.data_ptr<float>());
      drop_phase_rows(config.phase_dropout, config.seed, epoch, b, n, data.input_size(),
                      s.phase_begin, s.phase_end, x.data_ptr<float>());
    }
    const torch::Tensor input = x.narrow(0, 0, n);
    const torch::Tensor target = module->normalise_output(y.narrow(0, 0, n));
    const ScheduleValues values = cosine_restart_schedule(
        config, epoch, static_cast<double>(b) / static_cast<double>(batches), count);
    module->set_dropout_seed(mix_seed(config.seed, static_cast<std::uint64_t>(epoch) + 3,
                                      static_cast<std::uint64_t>(b)));
    s.optimizer->zero_grad();
    const torch::Tensor loss = torch::mse_loss(module->forward(input), target);
    loss.backward();
    s.optimizer->step(values);
    const double value = loss.item<double>();
    if (!std::isfinite(value)) {
      throw Error(fmt::format("training diverged: the loss is {} at epoch {}, batch {}", value,
                              epoch + 1, b + 1));
    }
    learning_rate = values.learning_rate;
    s.loss_sum += value * n;
    s.samples_done += n;
    s.batch = b + 1;
    const auto now = std::chrono::steady_clock::now();
    s.seconds += std::chrono::duration<double>(now - started).count();
    started = now;
    if (after_batch) {
      MoeBatchProgress p;
      p.epoch = epoch;
      p.batch = s.batch;
      p.batches = batches;
      p.samples_done = s.samples_done;
      p.samples_in_epoch = count;
      p.loss = s.loss_sum / static_cast<double>(s.samples_done);
      p.learning_rate = learning_rate;
      if (!after_batch(p) && s.batch < batches) return std::nullopt;
    }
  }
  MoeEpochReport report;
  report.epoch = epoch;
  report.samples = s.samples_done;
  report.train_loss = s.samples_done > 0 ? s.loss_sum / static_cast<double>(s.samples_done) : kNaN;
  report.seconds = s.seconds;
  report.learning_rate = learning_rate > 0.0
                             ? learning_rate
                             : cosine_restart_schedule(config, epoch, 1.0, count).learning_rate;
  const ValidationBreakdown validation = validation_breakdown();
  report.validation_loss = validation.loss;
  if (!validation.take_shares.empty()) {
    report.validation_worst_take = validation.take_shares.front().first;
    report.validation_worst_share = validation.take_shares.front().second;
  }
  s.history.push_back(report);
  s.epoch = epoch + 1;
  s.batch = 0;
  s.loss_sum = 0.0;
  s.samples_done = 0;
  s.seconds = 0.0;
  return report;
}

double MoeTrainer::validation_loss() const { return validation_breakdown().loss; }

MoeTrainer::ValidationBreakdown MoeTrainer::validation_breakdown() const {
  const State& s = *state_;
  ValidationBreakdown result;
  if (s.validation_ids.empty()) {
    result.loss = kNaN;
    return result;
  }
  const torch::NoGradGuard no_grad;
  MoeModule module = s.module;  // evaluating changes the mode for a while, nothing else
  const bool was_training = module->is_training();
  module->eval();
  const int chunk = 1024;
  torch::Tensor x = torch::empty({chunk, s.data->input_size()});
  torch::Tensor y = torch::empty({chunk, s.data->output_size()});
  const std::vector<DatasetSequence>& sequences = s.data->header().sequences;
  const std::vector<std::string>& sources = s.data->header().sources;
  std::vector<double> per_source(sources.size(), 0.0);
  double sum = 0.0;
  const long long total = validation_samples();
  for (long long first = 0; first < total; first += chunk) {
    const int n = static_cast<int>(std::min<long long>(chunk, total - first));
    const long long* ids = s.validation_ids.data() + first;
    fill_batch(*s.data, ids, n, s.config.posture_residual, x.data_ptr<float>(),
               y.data_ptr<float>());
    const torch::Tensor target = module->normalise_output(y.narrow(0, 0, n));
    const torch::Tensor error = module->forward(x.narrow(0, 0, n)) - target;
    const torch::Tensor row_sums = error.square().sum(1).to(torch::kFloat64).contiguous();
    const double* rows = row_sums.data_ptr<double>();
    for (int i = 0; i < n; ++i) {
      sum += rows[i];
      const int sequence = s.data->sequence_of(ids[i]);
      const int source = sequence >= 0 ? sequences[static_cast<size_t>(sequence)].source : -1;
      if (source >= 0 && static_cast<size_t>(source) < per_source.size()) {
        per_source[static_cast<size_t>(source)] += rows[i];
      }
    }
  }
  module->train(was_training);
  result.loss = sum / (static_cast<double>(total) * s.data->output_size());
  for (size_t i = 0; i < per_source.size(); ++i) {
    if (per_source[i] > 0.0) result.take_shares.emplace_back(sources[i], per_source[i] / sum);
  }
  std::stable_sort(result.take_shares.begin(), result.take_shares.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return result;
}

std::vector<std::string> MoeTrainer::validation_takes() const {
  const State& s = *state_;
  const DatasetHeader& header = s.data->header();
  const std::vector<char> held = held_out_sources(header, s.config);
  std::vector<std::string> takes;
  for (size_t i = 0; i < held.size() && i < header.sources.size(); ++i) {
    if (held[i]) takes.push_back(header.sources[i]);
  }
  return takes;
}

std::vector<float> MoeTrainer::predict(const float* x, int count) const {
  const State& s = *state_;
  const torch::NoGradGuard no_grad;
  MoeModule module = s.module;
  const bool was_training = module->is_training();
  module->eval();
  const torch::Tensor input =
      torch::from_blob(const_cast<float*>(x), {count, s.data->input_size()}, torch::kFloat32);
  const torch::Tensor out =
      (module->forward(input) * module->output_std() + module->output_mean()).contiguous();
  module->train(was_training);
  return std::vector<float>(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
}

std::vector<float> MoeTrainer::parameters() const {
  std::vector<float> flat;
  for (const torch::Tensor& t : state_->module->parameters()) {
    const torch::Tensor values = t.detach().contiguous();
    flat.insert(flat.end(), values.data_ptr<float>(), values.data_ptr<float>() + values.numel());
  }
  return flat;
}

// The checkpoint: a LibTorch archive with a tagged, versioned header, the module (parameters and
// statistics) under "model" and the optimiser's state under "optimizer".
void MoeTrainer::save_checkpoint(const std::string& path) const {
  const State& s = *state_;
  std::ostringstream bytes;
  try {
    torch::serialize::OutputArchive archive;
    archive.write("mib_format", c10::IValue(std::string(kFormat)));
    archive.write("mib_format_version", c10::IValue(kFormatVersion));
    archive.write("config", c10::IValue(format_config_json(s.config)));
    archive.write("data_fingerprint", c10::IValue(s.fingerprint));
    archive.write("dataset_path", c10::IValue(s.dataset_path));
    archive.write("epoch", c10::IValue(static_cast<int64_t>(s.epoch)));
    archive.write("batch", c10::IValue(static_cast<int64_t>(s.batch)));
    archive.write("loss_sum", c10::IValue(s.loss_sum));
    archive.write("samples_done", c10::IValue(static_cast<int64_t>(s.samples_done)));
    archive.write("seconds", c10::IValue(s.seconds));
    archive.write("profile_json", c10::IValue(s.profile_json));
    archive.write("skeleton_bvh", c10::IValue(s.skeleton_bvh));
    std::vector<double> train, validation, seconds, samples, rates;
    for (const MoeEpochReport& r : s.history) {
      train.push_back(r.train_loss);
      validation.push_back(r.validation_loss);
      seconds.push_back(r.seconds);
      samples.push_back(static_cast<double>(r.samples));
      rates.push_back(r.learning_rate);
    }
    archive.write("history_train", doubles_tensor(train), true);
    archive.write("history_validation", doubles_tensor(validation), true);
    archive.write("history_seconds", doubles_tensor(seconds), true);
    archive.write("history_samples", doubles_tensor(samples), true);
    archive.write("history_lr", doubles_tensor(rates), true);
    torch::serialize::OutputArchive model;
    s.module->save(model);
    archive.write("model", model);
    torch::serialize::OutputArchive optimizer;
    s.optimizer->save(optimizer);
    archive.write("optimizer", optimizer);
    archive.save_to(bytes);
  } catch (const c10::Error& e) {
    throw Error(
        fmt::format("{}: cannot write the checkpoint: {}", path, e.what_without_backtrace()));
  }
  write_file_atomically(path, bytes.str());
}

namespace {

void open_checkpoint(const std::string& path, torch::serialize::InputArchive& archive) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path + ": no such checkpoint");
  const std::string not_ours = path + ": not a training checkpoint (written by mib train)";
  try {
    archive.load_from(path);
  } catch (const c10::Error&) {
    throw Error(not_ours + "; it is not a LibTorch archive");
  } catch (const std::exception& e) {
    throw Error(not_ours + ": " + e.what());
  }
  c10::IValue value;
  if (!archive.try_read("mib_format", value) || !value.isString() ||
      value.toStringRef() != kFormat) {
    throw Error(not_ours);
  }
  if (!archive.try_read("mib_format_version", value) || !value.isInt() ||
      value.toInt() != kFormatVersion) {
    throw Error(fmt::format("{}: checkpoint version {} (this build reads version {})", path,
                            value.isInt() ? std::to_string(value.toInt()) : "?", kFormatVersion));
  }
}

c10::IValue read_value(torch::serialize::InputArchive& archive, const std::string& path,
                       const char* key) {
  c10::IValue out;
  if (!archive.try_read(key, out)) {
    throw Error(fmt::format("{}: damaged checkpoint: no \"{}\"", path, key));
  }
  return out;
}

}  // namespace

MoeConfig MoeTrainer::checkpoint_config(const std::string& checkpoint) {
  torch::serialize::InputArchive archive;
  open_checkpoint(checkpoint, archive);
  return parse_config_json(read_value(archive, checkpoint, "config").toStringRef(),
                           checkpoint + " (its config)");
}

MoeTrainer MoeTrainer::resume(const std::string& checkpoint, const DatasetReader& data,
                              const std::string& dataset_path) {
  torch::serialize::InputArchive archive;
  open_checkpoint(checkpoint, archive);
  const std::string& path = checkpoint;
  std::unique_ptr<State> state;
  try {
    const MoeConfig config =
        parse_config_json(read_value(archive, path, "config").toStringRef(), path + " (config)");
    const std::string fingerprint = read_value(archive, path, "data_fingerprint").toStringRef();
    if (fingerprint != data_fingerprint(data)) {
      throw Error(fmt::format(
          "{}: was trained on other data ({}, now {}); resume with the same dataset file ({})",
          path, fingerprint, data_fingerprint(data),
          read_value(archive, path, "dataset_path").toStringRef()));
    }
    state = make_state(config, data, dataset_path);
    state->epoch = static_cast<int>(read_value(archive, path, "epoch").toInt());
    state->batch = read_value(archive, path, "batch").toInt();
    state->loss_sum = read_value(archive, path, "loss_sum").toDouble();
    state->samples_done = read_value(archive, path, "samples_done").toInt();
    state->seconds = read_value(archive, path, "seconds").toDouble();
    c10::IValue text;
    if (archive.try_read("profile_json", text) && text.isString()) {
      state->profile_json = text.toStringRef();
    }
    if (archive.try_read("skeleton_bvh", text) && text.isString()) {
      state->skeleton_bvh = text.toStringRef();
    }
    torch::Tensor t[5];
    const char* keys[5] = {"history_train", "history_validation", "history_seconds",
                           "history_samples", "history_lr"};
    for (int i = 0; i < 5; ++i) archive.read(keys[i], t[i], true);
    const std::vector<double> train = tensor_doubles(t[0]), validation = tensor_doubles(t[1]),
                              seconds = tensor_doubles(t[2]), samples = tensor_doubles(t[3]),
                              rates = tensor_doubles(t[4]);
    for (size_t i = 0; i < train.size(); ++i) {
      MoeEpochReport r;
      r.epoch = static_cast<int>(i);
      r.train_loss = train[i];
      r.validation_loss = i < validation.size() ? validation[i] : kNaN;
      r.seconds = i < seconds.size() ? seconds[i] : 0.0;
      r.samples = i < samples.size() ? static_cast<long long>(samples[i]) : 0;
      r.learning_rate = i < rates.size() ? rates[i] : 0.0;
      state->history.push_back(r);
    }
    std::vector<std::vector<int64_t>> shapes;
    for (const torch::Tensor& p : state->module->parameters()) shapes.push_back(p.sizes().vec());
    torch::serialize::InputArchive model;
    archive.read("model", model);
    state->module->load(model);
    size_t i = 0;
    for (const torch::Tensor& p : state->module->parameters()) {
      if (p.sizes().vec() != shapes[i++]) {
        throw Error(path + ": the weights do not fit the network the config describes");
      }
    }
    torch::serialize::InputArchive optimizer;
    archive.read("optimizer", optimizer);
    state->optimizer->load(optimizer);
  } catch (const c10::Error& e) {
    throw Error(fmt::format("{}: damaged checkpoint: {}", path, e.what_without_backtrace()));
  }
  if (state->epoch < 0 || state->batch < 0 || state->samples_done < 0) {
    throw Error(path + ": damaged checkpoint: position out of range");
  }
  return MoeTrainer(std::move(state));
}

std::string MoeTrainer::metadata_json() const {
  const State& s = *state_;
  nlohmann::ordered_json json;
  json["trainer"] = "mib train";
  json["dataset"] = s.dataset_path;
  json["data_fingerprint"] = s.fingerprint;
  json["dataset_samples"] = s.data->samples();
  json["training_samples"] = training_samples();
  json["validation_samples"] = validation_samples();
  json["samples_per_epoch"] = samples_per_epoch();
  json["network"] = s.gated ? "phase-gated mixture of experts" : "plain (1 expert, no gating)";
  json["parameters"] = parameter_count();
  json["seed"] = s.config.seed;
  json["epochs_done"] = s.epoch;
  json["epochs"] = s.config.epochs;
  json["config"] = nlohmann::ordered_json::parse(format_config_json(s.config));
  nlohmann::ordered_json train = nlohmann::ordered_json::array(),
                         validation = nlohmann::ordered_json::array();
  double seconds = 0.0;
  for (const MoeEpochReport& r : s.history) {
    train.push_back(r.train_loss);
    validation.push_back(std::isfinite(r.validation_loss)
                             ? nlohmann::ordered_json(r.validation_loss)
                             : nlohmann::ordered_json());
    seconds += r.seconds;
  }
  json["final_train_loss"] = train.empty() ? nlohmann::ordered_json() : train.back();
  json["final_validation_loss"] = validation.empty() ? nlohmann::ordered_json() : validation.back();
  json["train_losses"] = train;
  json["validation_losses"] = validation;
  json["training_seconds"] = seconds;
  json["git_commit"] = std::string(MIB_GIT_COMMIT);
  return json.dump(2);
}

RuntimeModel MoeTrainer::runtime_model() const {
  const State& s = *state_;
  const DatasetHeader& header = s.data->header();
  const std::string& skeleton_bvh =
      header.skeleton_bvh.empty() ? s.skeleton_bvh : header.skeleton_bvh;
  const std::string& profile_json =
      header.profile_json.empty() ? s.profile_json : header.profile_json;
  if (skeleton_bvh.empty() || profile_json.empty()) {
    throw Error(s.dataset_path +
                ": the dataset records no skeleton or profile (it was built before they were "
                "added); rebuild it with mib prepare, or give them with --profile and --skeleton");
  }
  RuntimeModel model;
  model.skeleton = parse_bvh(skeleton_bvh, s.dataset_path + " (its skeleton)").skeleton;
  model.profile = parse_profile(profile_json, s.dataset_path + " (its profile)");
  model.dims = header.dims;
  model.bones = header.bones;
  model.bone_joints = header.bone_joints;
  model.contacts = header.contacts;
  model.style_labels = header.style_labels;
  const MoeModuleImpl& module = *s.module;
  MoeWeights& w = model.weights;
  w.gating_inputs = module.shape().gating_inputs;
  w.main_inputs = module.shape().main_inputs;
  for (size_t l = 0; l < module.gating_weights().size(); ++l) {
    DenseLayer layer;
    layer.weight = to_matrix(module.gating_weights()[l]);
    layer.bias = to_matrix(module.gating_biases()[l].unsqueeze(1)).col(0);
    w.gating.push_back(std::move(layer));
  }
  for (size_t l = 0; l < module.main_weights().size(); ++l) {
    ExpertLayer experts;
    for (int64_t e = 0; e < module.main_weights()[l].size(0); ++e) {
      DenseLayer layer;
      layer.weight = to_matrix(module.main_weights()[l][e]);
      layer.bias = to_matrix(module.main_biases()[l][e].unsqueeze(1)).col(0);
      experts.experts.push_back(std::move(layer));
    }
    w.main.push_back(std::move(experts));
  }
  w.input_mean = to_vector(header.input_mean);
  w.input_std = to_vector(header.input_std);
  w.output_mean = to_vector(s.output_mean);
  w.output_std = to_vector(s.output_std);
  model.posture_residual = s.config.posture_residual;
  model.precision = precision_of(s.config.precision);
  model.metadata_json = metadata_json();
  if (const std::string problem = validate_model(model); !problem.empty()) {
    throw Error("the exported model is inconsistent: " + problem);
  }
  return model;
}

}  // namespace mib::train
