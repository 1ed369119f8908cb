// Per-call latency of MoeNetwork::predict() (and per column of MoeBatchNetwork::predict_batch()
// at batch 64, "batch64" below) on a random model of the reference's size (J = 22,
// C = 5, P = 5, S = 0: 784 inputs, 757 outputs; 8 experts, main hidden 512, gating hidden 128),
// single-threaded, for each weight precision (float32, fp16, bf16, int8) and with experts of gate
// weight < 0.05 skipped.
//
// The call is memory-bandwidth bound, so it reports the weight bytes each call streams
// ("weight_MB") and the rate at which it streams them ("weight_bytes_per_second"). The gating
// network's last biases are spread so that a few experts dominate, as in trained networks;
// "experts" is the mean number of experts run per call. Inputs cycle through 64 random frames.
#include <benchmark/benchmark.h>

#include <vector>

#include "mib/runtime/moe_batch_network.h"
#include "mib/runtime/moe_network.h"
#include "runtime/model_test_support.h"

namespace {

const mib::RuntimeModel& paper_model() {
  static const mib::RuntimeModel model = [] {
    mib::test::TestModelShape shape;
    shape.dims = mib::FeatureDims{.joints = 22, .contacts = 5, .phase_channels = 5, .styles = 0};
    shape.experts = 8;
    shape.hidden = 512;
    shape.gating_hidden = 128;
    shape.gate_bias_spread = 2.5f;
    return mib::test::make_test_model(shape, 1);
  }();
  return model;
}

void predict(benchmark::State& state, mib::MoeOptions options) {
  const mib::RuntimeModel& model = paper_model();
  mib::MoeNetwork network(model, options);
  std::vector<Eigen::VectorXf> inputs;
  for (uint32_t seed = 1; seed <= 64; ++seed)
    inputs.push_back(mib::test::make_test_input(model, seed));
  Eigen::VectorXf y(network.output_size());
  size_t frame = 0;
  double bytes = 0.0;
  double experts = 0.0;
  for (auto _ : state) {
    network.predict(inputs[frame++ % inputs.size()], y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    bytes += static_cast<double>(network.streamed_weight_bytes());
    experts += network.active_experts();
  }
  const double calls = static_cast<double>(state.iterations());
  state.counters["weight_MB"] = bytes / calls / 1e6;
  state.counters["experts"] = experts / calls;
  state.counters["weight_bytes_per_second"] =
      benchmark::Counter(bytes, benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
  state.SetLabel(network.kernel_name());
}

using mib::MoeOptions;
using mib::WeightPrecision;

BENCHMARK_CAPTURE(predict, float32, MoeOptions{})->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, float16, MoeOptions{.weights = WeightPrecision::kFloat16})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, bfloat16, MoeOptions{.weights = WeightPrecision::kBFloat16})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, float16_portable,
                  MoeOptions{.weights = WeightPrecision::kFloat16, .simd = false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, bfloat16_portable,
                  MoeOptions{.weights = WeightPrecision::kBFloat16, .simd = false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, int8, MoeOptions{.weights = WeightPrecision::kInt8})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, int8_avx2,
                  MoeOptions{.weights = WeightPrecision::kInt8, .avx512 = false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, int8_portable,
                  MoeOptions{.weights = WeightPrecision::kInt8, .simd = false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, float32_skip_0_05, MoeOptions{.skip_gate_below = 0.05f})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, bfloat16_skip_0_05,
                  MoeOptions{.skip_gate_below = 0.05f, .weights = WeightPrecision::kBFloat16})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, int8_skip_0_05,
                  MoeOptions{.skip_gate_below = 0.05f, .weights = WeightPrecision::kInt8})
    ->Unit(benchmark::kMicrosecond);

// Time per column of a batch of 64 inputs.
void predict_batch(benchmark::State& state, mib::MoeOptions options) {
  const mib::RuntimeModel& model = paper_model();
  constexpr int kBatch = 64;
  mib::MoeBatchNetwork network(model, options, kBatch);
  Eigen::MatrixXf x(network.input_size(), kBatch), y(network.output_size(), kBatch);
  for (int j = 0; j < kBatch; ++j) {
    x.col(j) = mib::test::make_test_input(model, static_cast<uint32_t>(j + 1));
  }
  double expert_columns = 0.0;
  for (auto _ : state) {
    network.predict_batch(x, y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
    expert_columns += network.active_expert_columns();
  }
  const double calls = static_cast<double>(state.iterations());
  state.counters["experts"] = expert_columns / calls / kBatch;
  state.counters["columns_per_second"] =
      benchmark::Counter(calls * kBatch, benchmark::Counter::kIsRate, benchmark::Counter::kIs1000);
  state.SetLabel(network.kernel_name());
}

BENCHMARK_CAPTURE(predict_batch, batch64_float32, MoeOptions{})->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict_batch, batch64_float32_skip_0_05, MoeOptions{.skip_gate_below = 0.05f})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict_batch, batch64_float16_skip_0_05,
                  MoeOptions{.skip_gate_below = 0.05f, .weights = WeightPrecision::kFloat16})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict_batch, batch64_bfloat16_skip_0_05,
                  MoeOptions{.skip_gate_below = 0.05f, .weights = WeightPrecision::kBFloat16})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict_batch, batch64_int8_skip_0_05,
                  MoeOptions{.skip_gate_below = 0.05f, .weights = WeightPrecision::kInt8})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict_batch, batch64_int8_skip_0_05_avx2,
                  MoeOptions{
                      .skip_gate_below = 0.05f, .weights = WeightPrecision::kInt8, .avx512 = false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict_batch, batch64_int8_skip_0_05_portable,
                  MoeOptions{
                      .skip_gate_below = 0.05f, .weights = WeightPrecision::kInt8, .simd = false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict_batch, batch64_bfloat16_skip_0_05_portable,
                  MoeOptions{.skip_gate_below = 0.05f,
                             .weights = WeightPrecision::kBFloat16,
                             .simd = false})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
