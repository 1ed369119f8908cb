#include "mib/train/moe_bench.h"

#include <torch/types.h>
#include <torch/utils.h>

#include <chrono>
#include <vector>

#include "adamw_restarts.h"
#include "mib/train/pae_trainer.h"
#include "moe_module.h"

namespace mib::train {

MoeBenchResult bench_moe_training(const MoeBenchOptions& options) {
  set_torch_threads(options.threads);
  MoeShape shape;
  shape.input_size = options.input_size;
  shape.output_size = options.output_size;
  const int main_inputs = options.input_size - options.gating_inputs;
  for (int i = 0; i < options.input_size; ++i) {
    (i < main_inputs ? shape.main_inputs : shape.gating_inputs).push_back(i);
  }
  shape.experts = options.experts;
  shape.hidden = options.hidden;
  shape.gating_hidden = options.gating_hidden;
  shape.dropout = options.dropout;
  const std::vector<float> zeros_in(static_cast<size_t>(options.input_size), 0.0f),
      ones_in(static_cast<size_t>(options.input_size), 1.0f),
      zeros_out(static_cast<size_t>(options.output_size), 0.0f),
      ones_out(static_cast<size_t>(options.output_size), 1.0f);
  MoeModule module(shape, zeros_in, ones_in, zeros_out, ones_out, 1);
  module->train();
  AdamWRestarts optimizer(module->parameters());
  const ScheduleValues values{1e-4, 1e-6};
  // A small pool of synthetic batches, as fresh rows would come from a memory-mapped file.
  torch::manual_seed(1);
  const int pool = 8;
  const torch::Tensor x = torch::randn({pool, options.batch_size, options.input_size});
  const torch::Tensor y = torch::randn({pool, options.batch_size, options.output_size});
  MoeBenchResult result;
  for (const torch::Tensor& p : module->parameters()) result.parameters += p.numel();
  auto step = [&](long long i) {
    module->set_dropout_seed(static_cast<std::uint64_t>(i));
    optimizer.zero_grad();
    const torch::Tensor loss = torch::mse_loss(module->forward(x[i % pool]), y[i % pool]);
    loss.backward();
    optimizer.step(values);
    return loss.item<double>();
  };
  for (int i = 0; i < 3; ++i) step(i);  // warm-up: allocations, thread pools
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  double elapsed = 0.0;
  while (elapsed < options.seconds || result.batches < 2) {
    result.final_loss = step(result.batches);
    ++result.batches;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  result.seconds = elapsed;
  result.samples_per_s =
      static_cast<double>(result.batches * options.batch_size) / std::max(elapsed, 1e-9);
  return result;
}

}  // namespace mib::train
