// Inference of a RuntimeModel's mixture-of-experts network on Eigen (model.h has the equations).
//
// Blends expert outputs rather than weight matrices (the same function; it streams each expert's
// weights once instead of building a blended matrix). All buffers are sized in the constructor:
// predict() allocates nothing, so it can run every frame inside a game loop. One MoeNetwork per
// thread; several may share one RuntimeModel (read-only). Copies of a network share its 16-bit or
// int8 weight copy (read-only), so many characters' networks cost one copy. For many inputs at once
// (a crowd) MoeBatchNetwork (moe_batch_network.h) reads each expert's weights once per batch.
//
// A call is bound by memory bandwidth: it streams every weight of the experts it runs (30.8 MB in
// float32 for the reference's 7.7 M parameters). Two options cut those bytes: 16-bit or int8
// weight copies (MoeOptions::weights, half or a quarter of the bytes) and skipping experts with a
// negligible gate weight (MoeOptions::skip_gate_below). The gating network (0.1 MB in the
// reference) always computes in float32.
#ifndef MIB_RUNTIME_MOE_NETWORK_H_
#define MIB_RUNTIME_MOE_NETWORK_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "mib/runtime/model.h"

namespace mib {

struct MoePackedWeights;  // private (src/runtime/moe_common.h)

struct MoeOptions {
  // Experts whose gate weight is below this are skipped (their share is given to the others in
  // proportion); 0 runs every expert, exactly like training. The expert with the largest weight
  // always runs.
  float skip_gate_below = 0.0f;
  // The precision the weight matrices are read in. kFloat32 reads the model's own matrices;
  // kFloat16 and kBFloat16 make the network keep a 16-bit copy of the main network's matrices
  // (and a float32 copy of the gating network's, rounded to the same precision), rounded as
  // round_weights() rounds, so it computes what the float32 network computes on a model rounded to
  // that precision (up to the order of float additions). kInt8 keeps int8 codes and a scale per
  // row (model.h; a quarter of the float32 bytes) and also rounds each main layer's input to
  // 16-bit integers (one scale per input vector; src/runtime/matvec8.h), so it computes the
  // int8-rounded model up to that rounding (about 1e-5 of the largest input per value). Biases stay
  // float32.
  WeightPrecision weights = WeightPrecision::kFloat32;
  // With 16-bit or int8 weights: use the SIMD kernels the processor has (AVX2 + F16C + FMA for
  // 16 bits, AVX2 for int8); false forces the portable kernel (16 bits: the same results up to the
  // order of float additions; int8: the same bits).
  bool simd = true;
  // With simd, MoeBatchNetwork, and MoeNetwork with int8 weights, may use AVX-512 kernels where
  // the processor has them; false keeps them on AVX2 (MoeNetwork's 16-bit batch-1 kernels are
  // bandwidth-bound and use AVX2 only).
  bool avx512 = true;
};

// The recommended fast configuration (docs/runtime_speed.md, "Accuracy"): int8 weights and every
// expert: half of fp16's bytes per frame at float32's accuracy (normalised output error 4e-5 or
// less on the trained models; the LaFAN1 benchmark unchanged). Skipping experts as well cuts
// more bytes at a cost the trained models' dense gates make visible: skip_gate_below = 0.02
// changes L2P by about 0.5%, 0.05 by 5%.
inline constexpr MoeOptions kFastMoeOptions{.weights = WeightPrecision::kInt8};

// How the main network's matrix-vector products run.
enum class MoeKernel {
  kEigenFloat32,  // float32 weights of the model, Eigen's products
  kAvx2,          // 16-bit or int8 weight copies, AVX2 (+ F16C + FMA), chosen at run time
  kAvx512,        // MoeBatchNetwork: AVX-512F (+ F16C for widening; int8: + BW + VNNI);
                  // MoeNetwork: int8 only, AVX-512F + BW + VNNI; chosen at run time
  kPortable,      // 16-bit or int8 weight copies, plain C++
};

class MoeNetwork {
 public:
  // `model` must outlive the network and pass validate_model().
  explicit MoeNetwork(const RuntimeModel& model, MoeOptions options = {});

  int input_size() const;
  int output_size() const;

  // Raw features in, raw features out (normalisation is inside). `x` has input_size() values,
  // `y` gets output_size(). Allocates nothing.
  void predict(Eigen::Ref<const Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y);

  // The gate weights of the last predict() (one per expert): the gating network's softmax.
  const Eigen::VectorXf& gate() const { return gate_; }
  // The weights the last predict() blended the experts with: gate() with skipped experts set to 0
  // and the others renormalised to sum to 1 (equal to gate() without skipping).
  const Eigen::VectorXf& blend() const { return blend_; }
  // How many experts the last predict() ran.
  int active_experts() const { return active_count_; }
  // Bytes of weights and biases the last predict() read (gating and the experts it ran).
  size_t streamed_weight_bytes() const;

  const MoeOptions& options() const { return options_; }
  MoeKernel kernel() const { return kernel_; }
  const char* kernel_name() const;

 private:
  friend class MoeBatchNetwork;
  using Matvec16 = void (*)(const uint16_t* w, int rows, int cols, const float* x, float alpha,
                            float* y);
  using Matvec8 = void (*)(const int8_t* w, const float* scales, int rows, int cols,
                           const int16_t* x, float alpha, float* y);

  void run_main_layer(int layer, const Eigen::VectorXf& in, Eigen::VectorXf& out);

  const RuntimeModel* model_;
  MoeOptions options_;
  MoeKernel kernel_ = MoeKernel::kEigenFloat32;
  Matvec16 matvec16_ = nullptr;
  Matvec8 matvec8_ = nullptr;
  // With 16-bit or int8 weights: the copies, shared with the network's copies (never written).
  std::shared_ptr<const MoePackedWeights> packed_;
  Eigen::VectorXf gate_;
  Eigen::VectorXf blend_;
  std::vector<int> active_;  // indices of the experts to run, the first active_count_ entries
  int active_count_ = 0;
  // Scratch, sized in the constructor.
  Eigen::VectorXf gating_in_, gating_h1_, gating_h2_;
  Eigen::VectorXf main_in_, h1_, h2_, out_;
  std::vector<int16_t> activations_;  // int8: a layer's input as 16-bit integers
};

}  // namespace mib

#endif  // MIB_RUNTIME_MOE_NETWORK_H_
