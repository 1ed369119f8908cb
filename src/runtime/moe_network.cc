// MoeNetwork (moe_network.h): the network of model.h, blending expert outputs per layer.
#include "mib/runtime/moe_network.h"

#include <algorithm>
#include <cmath>

#include "matvec16.h"
#include "matvec8.h"
#include "moe_common.h"
#include "weight_precision.h"

namespace mib {
namespace {

// out = W in + b, then ELU unless it is the last layer.
void dense(const DenseLayer& layer, const Eigen::VectorXf& in, Eigen::VectorXf& out, bool elu) {
  out = layer.bias;
  out.noalias() += layer.weight * in;
  if (elu) elu_in_place(out);
}

}  // namespace

MoePackedWeights pack_weights(const RuntimeModel& model, WeightPrecision precision) {
  const MoeWeights& w = model.weights;
  const int experts = w.experts();
  MoePackedWeights packed;
  packed.precision = precision;
  if (precision != WeightPrecision::kFloat32) {
    packed.rounded_gating = w.gating;
    for (DenseLayer& layer : packed.rounded_gating) round_matrix(precision, &layer.weight);
  }
  for (int l = 0; l < 3; ++l) {
    MoePackedWeights::Layer& layer = packed.layers[static_cast<size_t>(l)];
    layer.rows = static_cast<int>(w.main[l].experts[0].weight.rows());
    layer.cols = static_cast<int>(w.main[l].experts[0].weight.cols());
    const size_t size = static_cast<size_t>(layer.rows) * static_cast<size_t>(layer.cols);
    if (precision == WeightPrecision::kFloat32) {
      layer.values.resize(size * static_cast<size_t>(experts));
    } else if (precision == WeightPrecision::kInt8) {
      layer.codes.assign(size * static_cast<size_t>(experts) + kInt8CodePadding, 0);
      layer.scales.resize(static_cast<size_t>(layer.rows) * static_cast<size_t>(experts));
    } else {
      layer.bits.resize(size * static_cast<size_t>(experts));
    }
    for (int e = 0; e < experts; ++e) {
      const Eigen::MatrixXf& weight = w.main[l].experts[e].weight;
      const size_t start = size * static_cast<size_t>(e);
      size_t i = start;
      for (int r = 0; r < layer.rows; ++r) {
        if (precision == WeightPrecision::kInt8) {
          const float range = int8_row_range(weight.row(r));
          layer.scales[static_cast<size_t>(e * layer.rows + r)] = int8_scale(range);
          for (int c = 0; c < layer.cols; ++c, ++i) layer.codes[i] = int8_code(weight(r, c), range);
          continue;
        }
        for (int c = 0; c < layer.cols; ++c, ++i) {
          if (precision == WeightPrecision::kFloat32) {
            layer.values[i] = weight(r, c);
          } else {
            layer.bits[i] = narrow_weight(weight(r, c), precision);
          }
        }
      }
    }
  }
  return packed;
}

void compute_gate(const std::vector<DenseLayer>& gating, const Eigen::VectorXf& in,
                  Eigen::VectorXf& h1, Eigen::VectorXf& h2, Eigen::VectorXf& gate) {
  if (gating.empty()) {
    gate.setOnes();
    return;
  }
  dense(gating[0], in, h1, true);
  dense(gating[1], h1, h2, true);
  dense(gating[2], h2, gate, false);
  // Softmax, shifted by the largest logit so that exp() cannot overflow.
  const float largest = gate.maxCoeff();
  for (Eigen::Index e = 0; e < gate.size(); ++e) gate[e] = std::exp(gate[e] - largest);
  gate /= gate.sum();
}

int choose_experts(const Eigen::VectorXf& gate, float threshold, Eigen::Ref<Eigen::VectorXf> blend,
                   std::vector<int>& active) {
  const int experts = static_cast<int>(gate.size());
  int best = 0;
  for (int e = 1; e < experts; ++e) {
    if (gate[e] > gate[best]) best = e;
  }
  int count = 0;
  float kept = 0.0f;
  for (int e = 0; e < experts; ++e) {
    if (e == best || !(gate[e] < threshold)) {
      active[static_cast<size_t>(count++)] = e;
      kept += gate[e];
    }
  }
  if (count == experts) {
    blend = gate;
    return count;
  }
  blend.setZero();
  for (int k = 0; k < count; ++k) {
    const int e = active[static_cast<size_t>(k)];
    blend[e] = gate[e] / kept;
  }
  return count;
}

MoeNetwork::MoeNetwork(const RuntimeModel& model, MoeOptions options)
    : model_(&model), options_(options) {
  const MoeWeights& w = model.weights;
  const int experts = w.experts();
  gate_ = Eigen::VectorXf::Ones(experts) / static_cast<float>(experts);
  blend_ = gate_;
  active_.resize(static_cast<size_t>(experts));
  for (int e = 0; e < experts; ++e) active_[static_cast<size_t>(e)] = e;
  active_count_ = experts;
  gating_in_.resize(static_cast<Eigen::Index>(w.gating_inputs.size()));
  if (w.gating.size() == 3) {
    gating_h1_.resize(w.gating[0].bias.size());
    gating_h2_.resize(w.gating[1].bias.size());
  }
  main_in_.resize(static_cast<Eigen::Index>(w.main_inputs.size()));
  h1_.resize(w.main[0].experts[0].bias.size());
  h2_.resize(w.main[1].experts[0].bias.size());
  out_.resize(w.main[2].experts[0].bias.size());

  if (options_.weights == WeightPrecision::kFloat32) return;
  if (options_.weights == WeightPrecision::kInt8) {
    kernel_ = MoeKernel::kPortable;
    if (options_.simd && options_.avx512) {
      matvec8_ = avx512_matvec8();
      if (matvec8_ != nullptr) kernel_ = MoeKernel::kAvx512;
    }
    if (matvec8_ == nullptr && options_.simd) {
      matvec8_ = avx2_matvec8();
      if (matvec8_ != nullptr) kernel_ = MoeKernel::kAvx2;
    }
    if (matvec8_ == nullptr) matvec8_ = portable_matvec8();
    int widest = 0;
    for (const ExpertLayer& layer : w.main) {
      widest = std::max(widest, static_cast<int>(layer.experts[0].weight.cols()));
    }
    activations_.assign(static_cast<size_t>(int8_activation_size(widest)), 0);
  } else {
    matvec16_ = options_.simd ? avx2_matvec16(options_.weights) : nullptr;
    kernel_ = matvec16_ != nullptr ? MoeKernel::kAvx2 : MoeKernel::kPortable;
    if (matvec16_ == nullptr) matvec16_ = portable_matvec16(options_.weights);
  }
  packed_ = std::make_shared<const MoePackedWeights>(pack_weights(model, options_.weights));
}

int MoeNetwork::input_size() const { return static_cast<int>(model_->weights.input_mean.size()); }

int MoeNetwork::output_size() const { return static_cast<int>(model_->weights.output_mean.size()); }

const char* MoeNetwork::kernel_name() const {
  const bool int8 = options_.weights == WeightPrecision::kInt8;
  const bool fp16 = options_.weights == WeightPrecision::kFloat16;
  switch (kernel_) {
    case MoeKernel::kEigenFloat32:
      return "eigen-float32";
    case MoeKernel::kAvx2:
      return int8 ? "avx2-int8" : fp16 ? "avx2-fp16" : "avx2-bf16";
    case MoeKernel::kPortable:
      return int8 ? "portable-int8" : fp16 ? "portable-fp16" : "portable-bf16";
    case MoeKernel::kAvx512:
      return "avx512-int8";  // int8 only
  }
  return "unknown";
}

void MoeNetwork::run_main_layer(int layer, const Eigen::VectorXf& in, Eigen::VectorXf& out) {
  const ExpertLayer& experts = model_->weights.main[layer];
  out.setZero();
  for (int k = 0; k < active_count_; ++k) {
    const int e = active_[static_cast<size_t>(k)];
    out += blend_[e] * experts.experts[e].bias;
  }
  if (kernel_ == MoeKernel::kEigenFloat32) {
    for (int k = 0; k < active_count_; ++k) {
      const int e = active_[static_cast<size_t>(k)];
      out.noalias() += blend_[e] * (experts.experts[e].weight * in);
    }
    return;
  }
  const MoePackedWeights::Layer& packed = packed_->layers[static_cast<size_t>(layer)];
  const size_t size = static_cast<size_t>(packed.rows) * static_cast<size_t>(packed.cols);
  if (options_.weights == WeightPrecision::kInt8) {
    // The input once for every expert: 16-bit integers and their scale.
    const float scale = quantize_activations(
        in.data(), packed.cols, int8_activation_limit(packed.cols), activations_.data());
    for (int k = 0; k < active_count_; ++k) {
      const int e = active_[static_cast<size_t>(k)];
      matvec8_(packed.codes.data() + size * static_cast<size_t>(e),
               packed.scales.data() + static_cast<size_t>(e) * static_cast<size_t>(packed.rows),
               packed.rows, packed.cols, activations_.data(), blend_[e] * scale, out.data());
    }
    return;
  }
  for (int k = 0; k < active_count_; ++k) {
    const int e = active_[static_cast<size_t>(k)];
    matvec16_(packed.bits.data() + size * static_cast<size_t>(e), packed.rows, packed.cols,
              in.data(), blend_[e], out.data());
  }
}

void MoeNetwork::predict(Eigen::Ref<const Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y) {
  const MoeWeights& w = model_->weights;
  gather_normalised(x, w, w.gating_inputs, gating_in_);
  gather_normalised(x, w, w.main_inputs, main_in_);
  compute_gate(packed_ ? packed_->rounded_gating : w.gating, gating_in_, gating_h1_, gating_h2_,
               gate_);
  active_count_ = choose_experts(gate_, options_.skip_gate_below, blend_, active_);
  run_main_layer(0, main_in_, h1_);
  elu_in_place(h1_);
  run_main_layer(1, h1_, h2_);
  elu_in_place(h2_);
  run_main_layer(2, h2_, out_);
  y.array() = out_.array() * w.output_std.array() + w.output_mean.array();
}

size_t MoeNetwork::streamed_weight_bytes() const {
  const MoeWeights& w = model_->weights;
  size_t bytes = 0;
  for (const DenseLayer& layer : w.gating) {
    bytes += static_cast<size_t>(layer.weight.size() + layer.bias.size()) * sizeof(float);
  }
  for (const ExpertLayer& layer : w.main) {
    bytes += static_cast<size_t>(active_count_) * expert_bytes(layer.experts[0], options_.weights);
  }
  return bytes;
}

}  // namespace mib
