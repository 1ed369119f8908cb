// The in-betweening network (reference-system.md section 5.1) as a LibTorch module: a gating
// network on the normalised phase block and three layers of E experts on the rest of the input,
// with the normalisation statistics inside as frozen buffers. Private to the training layer.
//
// Each main layer's weights are one [E, out, in] parameter and its biases one [E, out]; forward
// computes every expert's output for the whole batch with one matrix product ([B, in] x
// [in, E*out]) and blends the outputs with the gate weights. That is the same function as blending
// the weight matrices per sample (W = sum_e g_e W_e) and about ten times faster on a CPU
// (../shared/docs/dependencies.md). With one expert there is no gating network and g = (1).
//
// Dropout masks are drawn from a generator the caller seeds (set_dropout_seed), so a run is
// reproducible from its position alone.
#ifndef MIB_SRC_TRAIN_MOE_MODULE_H_
#define MIB_SRC_TRAIN_MOE_MODULE_H_

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>

#include <cstdint>
#include <vector>

namespace mib::train {

struct MoeShape {
  int input_size = 0;              // raw input X
  int output_size = 0;             // raw output Y
  std::vector<int> gating_inputs;  // indices into X (the phase block); empty with 1 expert
  std::vector<int> main_inputs;    // indices into X read by the main network
  int experts = 8;
  int hidden = 512;
  int gating_hidden = 128;
  double dropout = 0.3;
};

class MoeModuleImpl : public torch::nn::Module {
 public:
  // Weights uniform in +-sqrt(6 / (fan_in * fan_out)) drawn from `seed`, biases 0; statistics are
  // the dataset's (sizes input_size, output_size; std without zeros).
  MoeModuleImpl(const MoeShape& shape, const std::vector<float>& input_mean,
                const std::vector<float>& input_std, const std::vector<float>& output_mean,
                const std::vector<float>& output_std, std::uint64_t seed);

  // Raw X [B, input_size] -> normalised prediction y~ [B, output_size]. Dropout in train mode.
  torch::Tensor forward(const torch::Tensor& x);
  // The gate weights [B, E] for raw X (ones with one expert). Dropout in train mode.
  torch::Tensor gate(const torch::Tensor& x);
  // Raw Y -> normalised, the loss's target.
  torch::Tensor normalise_output(const torch::Tensor& y) const;

  void set_dropout_seed(std::uint64_t seed);

  const MoeShape& shape() const { return shape_; }
  // Gating layers (weight [out, in], bias [out]); main layers (weight [E, out, in], bias [E, out]).
  const std::vector<torch::Tensor>& gating_weights() const { return gating_weights_; }
  const std::vector<torch::Tensor>& gating_biases() const { return gating_biases_; }
  const std::vector<torch::Tensor>& main_weights() const { return main_weights_; }
  const std::vector<torch::Tensor>& main_biases() const { return main_biases_; }
  const torch::Tensor& input_mean() const { return input_mean_; }
  const torch::Tensor& input_std() const { return input_std_; }
  const torch::Tensor& output_mean() const { return output_mean_; }
  const torch::Tensor& output_std() const { return output_std_; }

 private:
  torch::Tensor dropout(const torch::Tensor& x);
  torch::Tensor gate_normalised(const torch::Tensor& xn);

  MoeShape shape_;
  at::Generator generator_;
  std::vector<torch::Tensor> gating_weights_, gating_biases_;
  std::vector<torch::Tensor> main_weights_, main_biases_;
  torch::Tensor input_mean_, input_std_, output_mean_, output_std_;
  torch::Tensor gating_index_, main_index_;
};
TORCH_MODULE(MoeModule);

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_MOE_MODULE_H_
