// The Periodic Autoencoder network (DeepPhase, reference-system.md section 3.2), in LibTorch.
//
// Input: windows [B, 3J, T] of joint velocity curves. The encoder's two convolutions map them to a
// latent [B, P, T]; from each latent channel's spectrum come a frequency, an amplitude and an
// offset, and from a per-channel linear layer a phase shift. The decoder sees only the sinusoids
// these four numbers define, so the network has to explain the motion by periodic curves. Private
// to the training layer: nothing outside src/train includes torch.
#ifndef MIB_SRC_TRAIN_PAE_NETWORK_H_
#define MIB_SRC_TRAIN_PAE_NETWORK_H_

#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>

#include <vector>

namespace mib::train {

struct PaeOutput {
  torch::Tensor reconstruction;  // [B, 3J, T]
  torch::Tensor latent;          // [B, P, T], the encoder's output
  torch::Tensor sinusoids;       // [B, P, T], what the decoder reads
  torch::Tensor phase;           // [B, P], cycles in (-0.5, 0.5]
  torch::Tensor frequency;       // [B, P], Hz
  torch::Tensor amplitude;       // [B, P]
  torch::Tensor offset;          // [B, P]
};

class PaeNetworkImpl : public torch::nn::Module {
 public:
  // `samples` = T (odd); `window_s` = the seconds the window spans.
  PaeNetworkImpl(int joints, int channels, int samples, double window_s);

  PaeOutput forward(const torch::Tensor& windows);

 private:
  int channels_;
  int samples_;
  torch::nn::Conv1d encoder1_{nullptr}, encoder2_{nullptr};
  torch::nn::BatchNorm1d encoder1_norm_{nullptr}, encoder2_norm_{nullptr};
  std::vector<torch::nn::Linear> phase_linear_;
  std::vector<torch::nn::BatchNorm1d> phase_norm_;
  torch::nn::Conv1d decoder1_{nullptr}, decoder2_{nullptr};
  torch::nn::BatchNorm1d decoder1_norm_{nullptr};
  torch::Tensor time_;           // [T], seconds from the window centre: linspace(-w/2, w/2, T)
  torch::Tensor bin_frequency_;  // [T/2], Hz of the rfft bins k >= 1: k / window
};
TORCH_MODULE(PaeNetwork);

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_PAE_NETWORK_H_
