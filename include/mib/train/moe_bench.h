// A training-speed benchmark of the in-betweening network (`mib bench-train`): forward, backward
// and the optimiser step of a network of the given size on synthetic data, timed for a few
// seconds. Torch-free header; the LibTorch code is in src/train.
#ifndef MIB_TRAIN_MOE_BENCH_H_
#define MIB_TRAIN_MOE_BENCH_H_

#include <cstdint>

namespace mib::train {

struct MoeBenchOptions {
  // The paper's LaFAN1 size: 784 inputs of which 130 (the phase block, last) gate, 757 outputs.
  int input_size = 784;
  int gating_inputs = 130;
  int output_size = 757;
  int experts = 8;
  int hidden = 512;
  int gating_hidden = 128;
  double dropout = 0.3;
  int batch_size = 256;
  int threads = 2;
  double seconds = 5.0;  // timed, after a short warm-up
};

struct MoeBenchResult {
  long long parameters = 0;
  long long batches = 0;
  double seconds = 0.0;
  double samples_per_s = 0.0;
  double final_loss = 0.0;
};

MoeBenchResult bench_moe_training(const MoeBenchOptions& options);

}  // namespace mib::train

#endif  // MIB_TRAIN_MOE_BENCH_H_
