#include "moe_module.h"

#include <ATen/CPUGeneratorImpl.h>
#include <fmt/core.h>
#include <torch/types.h>

#include <cmath>
#include <mutex>
#include <string>

namespace mib::train {
namespace {

torch::Tensor float_tensor(const std::vector<float>& values) {
  return torch::tensor(values, torch::dtype(torch::kFloat32));
}

torch::Tensor index_tensor(const std::vector<int>& indices) {
  std::vector<int64_t> wide(indices.begin(), indices.end());
  return torch::tensor(wide, torch::dtype(torch::kInt64));
}

// out = sum_e g_e (W_e h + b_e) for every sample: one product for all experts, then the blend.
torch::Tensor blend_experts(const torch::Tensor& h, const torch::Tensor& weight,
                            const torch::Tensor& bias, const torch::Tensor& gate) {
  const int64_t experts = weight.size(0), out = weight.size(1), in = weight.size(2);
  if (experts == 1) return torch::addmm(bias[0], h, weight[0].t());
  const torch::Tensor all =
      torch::mm(h, weight.view({experts * out, in}).t()).view({h.size(0), experts, out});
  return (all * gate.unsqueeze(2)).sum(1) + torch::mm(gate, bias);
}

}  // namespace

MoeModuleImpl::MoeModuleImpl(const MoeShape& shape, const std::vector<float>& input_mean,
                             const std::vector<float>& input_std,
                             const std::vector<float>& output_mean,
                             const std::vector<float>& output_std, std::uint64_t seed)
    : shape_(shape), generator_(at::make_generator<at::CPUGeneratorImpl>(seed)) {
  at::Generator init = at::make_generator<at::CPUGeneratorImpl>(seed);
  auto uniform = [&](std::vector<int64_t> sizes, int64_t fan_in, int64_t fan_out) {
    const double bound =
        std::sqrt(6.0 / (static_cast<double>(fan_in) * static_cast<double>(fan_out)));
    return torch::empty(sizes, torch::dtype(torch::kFloat32)).uniform_(-bound, bound, init);
  };
  const int64_t experts = shape.experts;
  if (experts > 1) {
    const int64_t sizes[4] = {static_cast<int64_t>(shape.gating_inputs.size()), shape.gating_hidden,
                              shape.gating_hidden, experts};
    for (int l = 0; l < 3; ++l) {
      gating_weights_.push_back(
          register_parameter(fmt::format("gating{}_weight", l),
                             uniform({sizes[l + 1], sizes[l]}, sizes[l], sizes[l + 1])));
      gating_biases_.push_back(
          register_parameter(fmt::format("gating{}_bias", l), torch::zeros({sizes[l + 1]})));
    }
  }
  const int64_t sizes[4] = {static_cast<int64_t>(shape.main_inputs.size()), shape.hidden,
                            shape.hidden, shape.output_size};
  for (int l = 0; l < 3; ++l) {
    main_weights_.push_back(
        register_parameter(fmt::format("main{}_weight", l),
                           uniform({experts, sizes[l + 1], sizes[l]}, sizes[l], sizes[l + 1])));
    main_biases_.push_back(
        register_parameter(fmt::format("main{}_bias", l), torch::zeros({experts, sizes[l + 1]})));
  }
  input_mean_ = register_buffer("input_mean", float_tensor(input_mean));
  input_std_ = register_buffer("input_std", float_tensor(input_std));
  output_mean_ = register_buffer("output_mean", float_tensor(output_mean));
  output_std_ = register_buffer("output_std", float_tensor(output_std));
  gating_index_ = register_buffer("gating_index", index_tensor(shape.gating_inputs));
  main_index_ = register_buffer("main_index", index_tensor(shape.main_inputs));
}

void MoeModuleImpl::set_dropout_seed(std::uint64_t seed) {
  const std::lock_guard<std::mutex> lock(generator_.mutex());
  generator_.set_current_seed(seed);
}

torch::Tensor MoeModuleImpl::dropout(const torch::Tensor& x) {
  if (!is_training() || shape_.dropout <= 0.0) return x;
  const double keep = 1.0 - shape_.dropout;
  const torch::Tensor mask = torch::empty_like(x).bernoulli_(keep, generator_).div_(keep);
  return x * mask;
}

torch::Tensor MoeModuleImpl::gate_normalised(const torch::Tensor& xn) {
  if (shape_.experts == 1) return torch::ones({xn.size(0), 1}, xn.options());
  torch::Tensor h = xn.index_select(1, gating_index_);
  for (size_t l = 0; l < 3; ++l) {
    h = torch::addmm(gating_biases_[l], dropout(h), gating_weights_[l].t());
    if (l < 2) h = torch::elu(h);
  }
  return torch::softmax(h, 1);
}

torch::Tensor MoeModuleImpl::gate(const torch::Tensor& x) {
  return gate_normalised((x - input_mean_) / input_std_);
}

torch::Tensor MoeModuleImpl::forward(const torch::Tensor& x) {
  const torch::Tensor xn = (x - input_mean_) / input_std_;
  const torch::Tensor g = gate_normalised(xn);
  torch::Tensor h = xn.index_select(1, main_index_);
  for (size_t l = 0; l < 3; ++l) {
    h = blend_experts(dropout(h), main_weights_[l], main_biases_[l], g);
    if (l < 2) h = torch::elu(h);
  }
  return h;
}

torch::Tensor MoeModuleImpl::normalise_output(const torch::Tensor& y) const {
  return (y - output_mean_) / output_std_;
}

}  // namespace mib::train
