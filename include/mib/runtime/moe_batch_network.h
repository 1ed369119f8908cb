// Inference of a RuntimeModel's mixture-of-experts network for many inputs at once (a batch: the
// characters of a crowd), computing what MoeNetwork::predict() computes for each column.
//
// One call streams each expert's weights once for the whole batch instead of once per input:
// the gates of every column come first (computed exactly as MoeNetwork computes them, so both
// choose the same experts), then, per layer and expert, the columns that blend that expert (all
// of them, or with MoeOptions::skip_gate_below only those whose gate keeps it) are gathered and
// multiplied by the expert's matrix in one matrix-matrix product, scaled by each column's blend
// weight and accumulated. The products read a row-major copy of the weights (float32, or the
// 16-bit or int8 copy of MoeOptions::weights) in tiles that stay in cache while every column uses
// them: AVX-512 or AVX2 (+ FMA, F16C) kernels chosen at run time, or portable C++. With int8
// weights each column's layer input is rounded to 16-bit integers as MoeNetwork rounds it and the
// sums are exact integers, so the batch differs from MoeNetwork only in the order of the float
// operations after them.
//
// All buffers are sized for `max_batch` columns in the constructor; predict_batch() allocates
// nothing. The weight copy is shared (read-only) by copies of a network, so one copy per thread
// costs only its scratch. `model` must outlive the network.
#ifndef MIB_RUNTIME_MOE_BATCH_NETWORK_H_
#define MIB_RUNTIME_MOE_BATCH_NETWORK_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "mib/runtime/model.h"
#include "mib/runtime/moe_network.h"

namespace mib {

class MoeBatchNetwork {
 public:
  // `max_batch` >= 1 columns per call.
  MoeBatchNetwork(const RuntimeModel& model, MoeOptions options, int max_batch);
  // The same network as `network` (model and options), sharing its 16-bit weight copy.
  MoeBatchNetwork(const MoeNetwork& network, int max_batch);
  // The same network as `other`, sharing its weight copy, for another batch size.
  MoeBatchNetwork(const MoeBatchNetwork& other, int max_batch);

  int input_size() const;
  int output_size() const;
  int max_batch() const { return max_batch_; }

  // Raw features in, raw features out, one column per input: `x` is input_size() x B, `y`
  // output_size() x B with 1 <= B <= max_batch() (e.g. leftCols(B) of larger matrices). Column j
  // of `y` is what MoeNetwork::predict() gives for column j of `x`, up to the order of float
  // additions. Allocates nothing.
  void predict_batch(Eigen::Ref<const Eigen::MatrixXf> x, Eigen::Ref<Eigen::MatrixXf> y);

  // Of the last call: the blend weights per column (experts x B, as MoeNetwork::blend()), the
  // expert-columns it ran, and the bytes of weights and biases it read (gating once per column
  // from cache, each expert that any column uses once).
  Eigen::Ref<const Eigen::MatrixXf> blend() const { return blend_.leftCols(batch_); }
  int active_expert_columns() const;
  size_t streamed_weight_bytes() const;

  const MoeOptions& options() const { return options_; }
  MoeKernel kernel() const { return kernel_; }
  const char* kernel_name() const;

 private:
  using Kernel = void (*)(const void* w, int rows, int cols, const float* x, int ldx, int n,
                          float* y, int ldy, float* scratch);
  using Kernel8 = void (*)(const int8_t* w, const float* scales, int rows, int cols,
                           const int16_t* x, int ldx, int n, float* y, int ldy, int16_t* scratch);

  MoeBatchNetwork(const RuntimeModel& model, MoeOptions options, int max_batch,
                  std::shared_ptr<const MoePackedWeights> packed);
  void run_main_layer(int layer, const Eigen::MatrixXf& in, Eigen::MatrixXf& out);
  void run_int8_layer(int layer, const Eigen::MatrixXf& in, Eigen::MatrixXf& out);

  const RuntimeModel* model_;
  MoeOptions options_;
  int max_batch_ = 0;
  MoeKernel kernel_ = MoeKernel::kPortable;
  Kernel gemm_ = nullptr;
  Kernel8 gemm8_ = nullptr;  // int8
  std::shared_ptr<const MoePackedWeights> packed_;
  int batch_ = 0;
  // Per column: gates, blend weights; per expert: the columns that use it.
  Eigen::MatrixXf blend_;  // experts x max_batch
  std::vector<std::vector<int>> columns_;
  std::vector<int> column_counts_;
  std::vector<int> active_;
  // Scratch, sized in the constructor.
  Eigen::VectorXf gate_, gating_in_, gating_h1_, gating_h2_;
  Eigen::MatrixXf main_in_, h1_, h2_, out_;  // features x max_batch
  Eigen::MatrixXf gathered_, product_;       // largest layer input / output x max_batch
  std::vector<float> tile_;
  // int8: every column's layer input as 16-bit integers (activation_stride_ values per column),
  // those of one expert's columns, the columns' scales, a tile of 16-bit codes.
  int activation_stride_ = 0;
  std::vector<int16_t> activations_, gathered_activations_;
  std::vector<float> activation_scales_;
  std::vector<int16_t> tile8_;
};

}  // namespace mib

#endif  // MIB_RUNTIME_MOE_BATCH_NETWORK_H_
