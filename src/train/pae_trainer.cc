#include "mib/train/pae_trainer.h"

#include <ATen/Parallel.h>
#include <fmt/core.h>
#include <torch/utils.h>

#include <chrono>
#include <cmath>

#include "adamw_restarts.h"
#include "epoch_order.h"
#include "mib/offline/error.h"
#include "pae_checkpoint.h"
#include "pae_model_impl.h"

namespace mib::train {

void set_torch_threads(int threads) { at::set_num_threads(std::max(1, threads)); }

struct PaeTrainer::State {
  std::shared_ptr<PaeModel::Impl> model;
  std::unique_ptr<AdamWRestarts> optimizer;
  std::string data_fingerprint;
  std::vector<double> losses;
};

PaeTrainer::PaeTrainer(std::unique_ptr<State> state) : state_(std::move(state)) {}
PaeTrainer::PaeTrainer(PaeTrainer&&) noexcept = default;
PaeTrainer& PaeTrainer::operator=(PaeTrainer&&) noexcept = default;
PaeTrainer::~PaeTrainer() = default;

PaeTrainer::PaeTrainer(const PaeOptions& options, int num_joints, double fps,
                       const std::string& profile_json) {
  if (const std::string problem = validate_options(options); !problem.empty()) {
    throw Error("invalid training options: " + problem);
  }
  if (num_joints < 1) throw Error("the skeleton has no joints");
  if (!(fps > 0.0)) throw Error("the frame rate must be positive");
  // The weights are the only thing drawn from LibTorch's generator.
  torch::manual_seed(options.seed);
  state_ = std::make_unique<State>();
  state_->model = std::make_shared<PaeModel::Impl>(options, num_joints, fps, profile_json);
  state_->optimizer = std::make_unique<AdamWRestarts>(state_->model->network->parameters());
}

PaeTrainer PaeTrainer::resume(const std::string& path) {
  PaeCheckpointReader reader(path);
  const PaeCheckpointHeader& header = reader.header();
  auto state = std::make_unique<State>();
  state->model = std::make_shared<PaeModel::Impl>(header.options, header.num_joints, header.fps,
                                                  header.profile_json);
  state->model->epochs_done = header.epochs_done;
  reader.load_network(state->model->network);
  state->optimizer = std::make_unique<AdamWRestarts>(state->model->network->parameters());
  reader.load_optimizer(*state->optimizer);
  state->data_fingerprint = header.data_fingerprint;
  state->losses = header.loss_history;
  return PaeTrainer(std::move(state));
}

const PaeOptions& PaeTrainer::options() const { return state_->model->options; }
int PaeTrainer::epochs_done() const { return state_->model->epochs_done; }
void PaeTrainer::set_epochs(int epochs) { state_->model->options.epochs = std::max(1, epochs); }
const std::string& PaeTrainer::data_fingerprint() const { return state_->data_fingerprint; }
const std::vector<double>& PaeTrainer::loss_history() const { return state_->losses; }

long long PaeTrainer::windows_per_epoch(const PaeDataset& data) const {
  const long long limit = options().max_windows_per_epoch;
  return limit > 0 ? std::min(limit, data.num_windows()) : data.num_windows();
}

PaeEpochReport PaeTrainer::train_epoch(
    const PaeDataset& data, const std::function<void(const PaeBatchProgress&)>& progress) {
  PaeModel::Impl& model = *state_->model;
  if (data.num_joints() != model.num_joints || data.window_samples() != model.samples) {
    throw Error(fmt::format(
        "the data ({} joints, windows of {} samples) do not fit the model ({} joints, {} samples)",
        data.num_joints(), data.window_samples(), model.num_joints, model.samples));
  }
  const std::string fingerprint = data.fingerprint();
  if (!state_->data_fingerprint.empty() && state_->data_fingerprint != fingerprint) {
    throw Error(fmt::format(
        "the training data differ from those of the epochs already done ({} now, {} before); "
        "resume with the same files, split and profile, or start a new training",
        fingerprint, state_->data_fingerprint));
  }
  const PaeOptions& options = model.options;
  const int epoch = model.epochs_done;
  const long long count = windows_per_epoch(data);
  const int batch = options.batch_size;
  // Batch norm cannot train on a single window, so a last batch of one is left out.
  const long long batches = count / batch + (count % batch >= 2 ? 1 : 0);
  if (batches == 0) {
    throw Error(fmt::format("too little data to train: {} windows (at least 2 needed)", count));
  }
  const auto started = std::chrono::steady_clock::now();
  const std::vector<long long> order = epoch_order(data.num_windows(), count, options.seed, epoch);

  PaeNetwork& network = model.network;
  network->train();
  torch::Tensor buffer = torch::empty({batch, 3 * model.num_joints, model.samples});
  PaeEpochReport report;
  report.epoch = epoch;
  double loss_sum = 0.0;
  long long done = 0;
  for (long long b = 0; b < batches; ++b) {
    const int size = static_cast<int>(std::min<long long>(batch, count - done));
    data.fill(order.data() + done, size, buffer.data_ptr<float>());
    const torch::Tensor input = buffer.narrow(0, 0, size);
    const ScheduleValues values = cosine_restart_schedule(
        options, epoch, static_cast<double>(b) / static_cast<double>(batches), count);
    state_->optimizer->zero_grad();
    const PaeOutput out = network->forward(input);
    const torch::Tensor loss = torch::mse_loss(out.reconstruction, input);
    loss.backward();
    state_->optimizer->step(values);
    const double value = loss.item<double>();
    if (!std::isfinite(value)) {
      throw Error(fmt::format("training diverged: the loss is {} at epoch {}, batch {}", value,
                              epoch + 1, b + 1));
    }
    loss_sum += value * size;
    done += size;
    report.learning_rate = values.learning_rate;
    if (progress) {
      PaeBatchProgress p;
      p.epoch = epoch;
      p.windows_done = done;
      p.windows_in_epoch = count;
      p.loss = loss_sum / static_cast<double>(done);
      p.learning_rate = values.learning_rate;
      progress(p);
    }
  }
  report.windows = done;
  report.loss = loss_sum / static_cast<double>(done);
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  state_->data_fingerprint = fingerprint;
  state_->losses.push_back(report.loss);
  ++model.epochs_done;
  return report;
}

void PaeTrainer::save(const std::string& path) const {
  const PaeModel::Impl& model = *state_->model;
  PaeCheckpointHeader header;
  header.options = model.options;
  header.num_joints = model.num_joints;
  header.fps = model.fps;
  header.profile_json = model.profile_json;
  header.epochs_done = model.epochs_done;
  header.data_fingerprint = state_->data_fingerprint;
  header.loss_history = state_->losses;
  write_pae_checkpoint(path, header, model.network, state_->optimizer.get());
}

PaeModel PaeTrainer::model() const { return PaeModel(state_->model); }

std::vector<float> PaeTrainer::parameters() const {
  std::vector<float> flat;
  auto append = [&](const torch::Tensor& tensor) {
    const torch::Tensor values = tensor.detach().to(torch::kFloat).contiguous();
    const float* data = values.data_ptr<float>();
    flat.insert(flat.end(), data, data + values.numel());
  };
  for (const torch::Tensor& t : state_->model->network->parameters()) append(t);
  for (const torch::Tensor& t : state_->model->network->buffers()) append(t);
  return flat;
}

}  // namespace mib::train
