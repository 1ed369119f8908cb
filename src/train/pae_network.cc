#include "pae_network.h"

#include <torch/fft.h>

#include <cmath>
#include <string>

namespace mib::train {
namespace {

constexpr double kTwoPi = 6.283185307179586;
// Keeps the frequency quotient and the amplitude's square root differentiable on a latent channel
// that is constant over the window (a still pose gives one): its power is exactly 0 there.
constexpr double kPowerEpsilon = 1e-8;

torch::nn::Conv1d temporal_convolution(int in, int out, int samples) {
  // Kernel T with (T-1)/2 zero padding: every output sample sees the whole window, and the output
  // keeps the input's length.
  return torch::nn::Conv1d(
      torch::nn::Conv1dOptions(in, out, samples).stride(1).padding((samples - 1) / 2).bias(true));
}

}  // namespace

PaeNetworkImpl::PaeNetworkImpl(int joints, int channels, int samples, double window_s)
    : channels_(channels), samples_(samples) {
  const int inputs = 3 * joints;
  encoder1_ = register_module("encoder1", temporal_convolution(inputs, joints, samples));
  encoder1_norm_ = register_module("encoder1_norm", torch::nn::BatchNorm1d(joints));
  encoder2_ = register_module("encoder2", temporal_convolution(joints, channels, samples));
  encoder2_norm_ = register_module("encoder2_norm", torch::nn::BatchNorm1d(channels));
  for (int c = 0; c < channels; ++c) {
    phase_linear_.push_back(
        register_module("phase_linear" + std::to_string(c), torch::nn::Linear(samples, 2)));
    phase_norm_.push_back(
        register_module("phase_norm" + std::to_string(c), torch::nn::BatchNorm1d(2)));
  }
  decoder1_ = register_module("decoder1", temporal_convolution(channels, joints, samples));
  decoder1_norm_ = register_module("decoder1_norm", torch::nn::BatchNorm1d(joints));
  decoder2_ = register_module("decoder2", temporal_convolution(joints, inputs, samples));

  time_ = torch::linspace(-0.5 * window_s, 0.5 * window_s, samples);
  // The reference's bin frequencies: k / window for k = 1 .. T/2 (the DC bin is left out).
  bin_frequency_ = torch::arange(1, samples / 2 + 1, torch::kFloat) / window_s;
}

PaeOutput PaeNetworkImpl::forward(const torch::Tensor& windows) {
  PaeOutput out;
  torch::Tensor hidden = torch::elu(encoder1_norm_(encoder1_(windows)));
  out.latent = torch::elu(encoder2_norm_(encoder2_(hidden)));

  // Spectrum of each latent channel over the window.
  // The norm is spelled out (it is the default): with it left as nullopt, GCC 12 warns of an
  // uninitialised optional inside the inlined torch wrapper.
  const torch::Tensor spectrum = torch::fft::rfft(out.latent, samples_, /*dim=*/2, "backward");
  const torch::Tensor power = torch::view_as_real(spectrum).pow(2).sum(-1);  // [B, P, T/2 + 1]
  const torch::Tensor ac_power = power.slice(2, 1);
  const torch::Tensor total = ac_power.sum(2);
  out.frequency = (ac_power * bin_frequency_).sum(2) / (total + kPowerEpsilon);
  out.amplitude = 2.0 * torch::sqrt(total + kPowerEpsilon) / samples_;
  out.offset = torch::real(spectrum.select(2, 0)) / samples_;

  std::vector<torch::Tensor> phases;
  for (int c = 0; c < channels_; ++c) {
    const torch::Tensor v = phase_norm_[c](phase_linear_[c](out.latent.select(1, c)));
    phases.push_back(torch::atan2(v.select(1, 1), v.select(1, 0)) / kTwoPi);
  }
  out.phase = torch::stack(phases, 1);

  // a sin(2 pi (f t + s)) + b over the window's time axis.
  const torch::Tensor angle =
      kTwoPi * (out.frequency.unsqueeze(2) * time_ + out.phase.unsqueeze(2));
  out.sinusoids = out.amplitude.unsqueeze(2) * torch::sin(angle) + out.offset.unsqueeze(2);

  out.reconstruction = decoder2_(torch::elu(decoder1_norm_(decoder1_(out.sinusoids))));
  return out;
}

}  // namespace mib::train
