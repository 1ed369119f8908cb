#include "mib/train/pae_model.h"

#include <fmt/core.h>
#include <torch/utils.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "mib/offline/error.h"
#include "mib/train/pae_input.h"
#include "pae_checkpoint.h"
#include "pae_model_impl.h"

namespace mib::train {
namespace {

// Windows per forward pass when extracting: large enough to amortise the per-call overhead, small
// enough to keep a batch of 61-sample windows of a 22-joint skeleton around 8 MB.
constexpr int kExtractBatch = 512;

}  // namespace

PaeModel::PaeModel(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
PaeModel::PaeModel(PaeModel&&) noexcept = default;
PaeModel& PaeModel::operator=(PaeModel&&) noexcept = default;
PaeModel::~PaeModel() = default;

PaeModel PaeModel::load(const std::string& path) {
  PaeCheckpointReader reader(path);
  const PaeCheckpointHeader& header = reader.header();
  auto impl =
      std::make_shared<Impl>(header.options, header.num_joints, header.fps, header.profile_json);
  impl->epochs_done = header.epochs_done;
  reader.load_network(impl->network);
  return PaeModel(std::move(impl));
}

const PaeOptions& PaeModel::options() const { return impl_->options; }
int PaeModel::num_joints() const { return impl_->num_joints; }
double PaeModel::fps() const { return impl_->fps; }
int PaeModel::window_samples() const { return impl_->samples; }
int PaeModel::epochs_trained() const { return impl_->epochs_done; }
const std::string& PaeModel::profile_json() const { return impl_->profile_json; }

PhaseSeries PaeModel::extract(const Eigen::MatrixXf& curves) const {
  if (curves.cols() != 3 * impl_->num_joints) {
    throw Error(fmt::format("the phase model reads {} joints ({} curves), the motion has {} curves",
                            impl_->num_joints, 3 * impl_->num_joints, curves.cols()));
  }
  const int frames = static_cast<int>(curves.rows());
  const int channels = impl_->options.channels;
  const int samples = impl_->samples;
  const long long window_size = curves.cols() * samples;
  PhaseSeries series;
  series.fps = impl_->fps;
  series.resize(frames, channels);
  if (frames == 0) return series;

  PaeNetwork& network = impl_->network;
  const bool was_training = network->is_training();
  network->eval();
  const torch::NoGradGuard no_grad;
  for (int start = 0; start < frames; start += kExtractBatch) {
    const int count = std::min(kExtractBatch, frames - start);
    torch::Tensor batch = torch::empty({count, curves.cols(), samples});
    float* data = batch.data_ptr<float>();
    for (int i = 0; i < count; ++i) {
      copy_pae_window(curves, start + i, samples, data + i * window_size);
    }
    const PaeOutput out = network->forward(batch);
    const torch::Tensor phase = out.phase.contiguous();
    const torch::Tensor frequency = out.frequency.contiguous();
    const torch::Tensor amplitude = out.amplitude.contiguous();
    const torch::Tensor offset = out.offset.contiguous();
    for (int i = 0; i < count; ++i) {
      for (int c = 0; c < channels; ++c) {
        const long long k = static_cast<long long>(i) * channels + c;
        series.phase(start + i, c) = wrap_phase(phase.data_ptr<float>()[k]);
        series.frequency(start + i, c) = frequency.data_ptr<float>()[k];
        series.amplitude(start + i, c) = amplitude.data_ptr<float>()[k];
        series.offset(start + i, c) = offset.data_ptr<float>()[k];
      }
    }
  }
  if (was_training) network->train();
  return series;
}

}  // namespace mib::train
