#include "adamw_restarts.h"

#include <fmt/core.h>
#include <torch/utils.h>

#include <cmath>
#include <string>

#include "mib/offline/error.h"

namespace mib::train {

AdamWRestarts::AdamWRestarts(std::vector<torch::Tensor> parameters, double beta1, double beta2,
                             double epsilon)
    : parameters_(std::move(parameters)), beta1_(beta1), beta2_(beta2), epsilon_(epsilon) {
  for (const torch::Tensor& p : parameters_) {
    first_moments_.push_back(torch::zeros_like(p));
    second_moments_.push_back(torch::zeros_like(p));
    denominators_.push_back(torch::empty_like(p));
  }
}

void AdamWRestarts::zero_grad() {
  for (torch::Tensor& p : parameters_) {
    if (p.grad().defined()) p.mutable_grad().zero_();
  }
}

void AdamWRestarts::step(const ScheduleValues& values) {
  const torch::NoGradGuard no_grad;
  ++steps_;
  const double t = static_cast<double>(steps_);
  const double step_size =
      values.learning_rate * std::sqrt(1.0 - std::pow(beta2_, t)) / (1.0 - std::pow(beta1_, t));
  for (size_t i = 0; i < parameters_.size(); ++i) {
    torch::Tensor& p = parameters_[i];
    if (!p.grad().defined()) continue;
    const torch::Tensor& g = p.grad();
    first_moments_[i].mul_(beta1_).add_(g, 1.0 - beta1_);
    second_moments_[i].mul_(beta2_).addcmul_(g, g, 1.0 - beta2_);
    if (values.weight_decay != 0.0) p.mul_(1.0 - values.weight_decay);
    torch::Tensor& denominator = denominators_[i];
    torch::sqrt_out(denominator, second_moments_[i]).add_(epsilon_);
    p.addcdiv_(first_moments_[i], denominator, -step_size);
  }
}

void AdamWRestarts::save(torch::serialize::OutputArchive& archive) const {
  archive.write("steps", c10::IValue(static_cast<int64_t>(steps_)));
  for (size_t i = 0; i < parameters_.size(); ++i) {
    archive.write(fmt::format("m{}", i), first_moments_[i], /*is_buffer=*/true);
    archive.write(fmt::format("v{}", i), second_moments_[i], /*is_buffer=*/true);
  }
}

void AdamWRestarts::load(torch::serialize::InputArchive& archive) {
  c10::IValue steps;
  if (!archive.try_read("steps", steps) || !steps.isInt()) {
    throw Error("the checkpoint has no optimiser step count");
  }
  std::vector<torch::Tensor> first(parameters_.size()), second(parameters_.size());
  for (size_t i = 0; i < parameters_.size(); ++i) {
    if (!archive.try_read(fmt::format("m{}", i), first[i], true) ||
        !archive.try_read(fmt::format("v{}", i), second[i], true) ||
        !first[i].sizes().equals(parameters_[i].sizes()) ||
        !second[i].sizes().equals(parameters_[i].sizes())) {
      throw Error(fmt::format("the checkpoint's optimiser state does not match parameter {}", i));
    }
  }
  steps_ = steps.toInt();
  first_moments_ = std::move(first);
  second_moments_ = std::move(second);
}

}  // namespace mib::train
