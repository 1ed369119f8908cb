// MoeBatchNetwork (moe_batch_network.h).
#include "mib/runtime/moe_batch_network.h"

#include <algorithm>

#include "gemm.h"
#include "matvec8.h"
#include "moe_common.h"
#include "weight_precision.h"

namespace mib {

MoeBatchNetwork::MoeBatchNetwork(const RuntimeModel& model, MoeOptions options, int max_batch)
    : MoeBatchNetwork(model, options, max_batch, nullptr) {}

MoeBatchNetwork::MoeBatchNetwork(const MoeNetwork& network, int max_batch)
    : MoeBatchNetwork(*network.model_, network.options_, max_batch, network.packed_) {}

MoeBatchNetwork::MoeBatchNetwork(const MoeBatchNetwork& other, int max_batch)
    : MoeBatchNetwork(*other.model_, other.options_, max_batch, other.packed_) {}

MoeBatchNetwork::MoeBatchNetwork(const RuntimeModel& model, MoeOptions options, int max_batch,
                                 std::shared_ptr<const MoePackedWeights> packed)
    : model_(&model), options_(options), max_batch_(std::max(1, max_batch)) {
  const MoeWeights& w = model.weights;
  const int experts = w.experts();
  const bool int8 = options_.weights == WeightPrecision::kInt8;
  kernel_ = MoeKernel::kPortable;
  if (options_.simd && options_.avx512) {
    if (int8) {
      gemm8_ = avx512_gemm8();
    } else {
      gemm_ = avx512_gemm(options_.weights);
    }
    if (gemm_ != nullptr || gemm8_ != nullptr) kernel_ = MoeKernel::kAvx512;
  }
  if (gemm_ == nullptr && gemm8_ == nullptr && options_.simd) {
    if (int8) {
      gemm8_ = avx2_gemm8();
    } else {
      gemm_ = avx2_gemm(options_.weights);
    }
    if (gemm_ != nullptr || gemm8_ != nullptr) kernel_ = MoeKernel::kAvx2;
  }
  if (gemm_ == nullptr && gemm8_ == nullptr) {
    if (int8) {
      gemm8_ = portable_gemm8();
    } else {
      gemm_ = portable_gemm(options_.weights);
    }
  }
  packed_ = packed != nullptr
                ? std::move(packed)
                : std::make_shared<const MoePackedWeights>(pack_weights(model, options_.weights));

  const Eigen::Index batch = max_batch_;
  blend_.setZero(experts, batch);
  columns_.assign(static_cast<size_t>(experts), std::vector<int>(static_cast<size_t>(batch)));
  column_counts_.assign(static_cast<size_t>(experts), 0);
  active_.resize(static_cast<size_t>(experts));
  gate_.resize(experts);
  gating_in_.resize(static_cast<Eigen::Index>(w.gating_inputs.size()));
  if (w.gating.size() == 3) {
    gating_h1_.resize(w.gating[0].bias.size());
    gating_h2_.resize(w.gating[1].bias.size());
  }
  main_in_.resize(static_cast<Eigen::Index>(w.main_inputs.size()), batch);
  h1_.resize(w.main[0].experts[0].bias.size(), batch);
  h2_.resize(w.main[1].experts[0].bias.size(), batch);
  out_.resize(w.main[2].experts[0].bias.size(), batch);
  int widest_in = 0, widest_out = 0;
  for (const MoePackedWeights::Layer& layer : packed_->layers) {
    widest_in = std::max(widest_in, layer.cols);
    widest_out = std::max(widest_out, layer.rows);
  }
  gathered_.resize(widest_in, batch);
  product_.resize(widest_out, batch);
  tile_.resize(static_cast<size_t>(kGemmTileRows) * static_cast<size_t>(widest_in));
  if (int8) {
    activation_stride_ = int8_activation_size(widest_in);
    const size_t values = static_cast<size_t>(activation_stride_) * static_cast<size_t>(batch);
    activations_.assign(values, 0);
    gathered_activations_.assign(values, 0);
    activation_scales_.assign(static_cast<size_t>(batch), 0.0f);
    tile8_.assign(static_cast<size_t>(kGemmTileRows) * static_cast<size_t>(activation_stride_), 0);
  }
}

int MoeBatchNetwork::input_size() const {
  return static_cast<int>(model_->weights.input_mean.size());
}

int MoeBatchNetwork::output_size() const {
  return static_cast<int>(model_->weights.output_mean.size());
}

const char* MoeBatchNetwork::kernel_name() const {
  static const char* const kNames[3][4] = {
      {"portable-gemm-float32", "portable-gemm-fp16", "portable-gemm-bf16", "portable-gemm-int8"},
      {"avx2-gemm-float32", "avx2-gemm-fp16", "avx2-gemm-bf16", "avx2-gemm-int8"},
      {"avx512-gemm-float32", "avx512-gemm-fp16", "avx512-gemm-bf16", "avx512-gemm-int8"}};
  const int isa = kernel_ == MoeKernel::kAvx512 ? 2 : kernel_ == MoeKernel::kAvx2 ? 1 : 0;
  return kNames[isa][static_cast<int>(options_.weights)];
}

void MoeBatchNetwork::run_main_layer(int layer, const Eigen::MatrixXf& in, Eigen::MatrixXf& out) {
  const ExpertLayer& experts = model_->weights.main[layer];
  const MoePackedWeights::Layer& packed = packed_->layers[static_cast<size_t>(layer)];
  const int count = static_cast<int>(experts.experts.size());
  const Eigen::Index rows = packed.rows;
  const Eigen::Index cols = packed.cols;
  // Biases first, in expert order per column, as MoeNetwork adds them.
  out.leftCols(batch_).setZero();
  for (int e = 0; e < count; ++e) {
    const std::vector<int>& columns = columns_[static_cast<size_t>(e)];
    for (int k = 0; k < column_counts_[static_cast<size_t>(e)]; ++k) {
      const int j = columns[static_cast<size_t>(k)];
      out.col(j) += blend_(e, j) * experts.experts[e].bias;
    }
  }
  const size_t size = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  if (options_.weights == WeightPrecision::kInt8) {
    run_int8_layer(layer, in, out);
    return;
  }
  for (int e = 0; e < count; ++e) {
    const int n = column_counts_[static_cast<size_t>(e)];
    if (n == 0) continue;
    const std::vector<int>& columns = columns_[static_cast<size_t>(e)];
    const float* source = in.data();
    Eigen::Index ld = in.rows();
    if (n != batch_) {
      for (int k = 0; k < n; ++k)
        gathered_.col(k).head(cols) = in.col(columns[static_cast<size_t>(k)]);
      source = gathered_.data();
      ld = gathered_.rows();
    }
    const void* weights =
        options_.weights == WeightPrecision::kFloat32
            ? static_cast<const void*>(packed.values.data() + size * static_cast<size_t>(e))
            : static_cast<const void*>(packed.bits.data() + size * static_cast<size_t>(e));
    gemm_(weights, packed.rows, packed.cols, source, static_cast<int>(ld), n, product_.data(),
          static_cast<int>(product_.rows()), tile_.data());
    for (int k = 0; k < n; ++k) {
      const int j = columns[static_cast<size_t>(k)];
      out.col(j).noalias() += blend_(e, j) * product_.col(k).head(rows);
    }
  }
}

void MoeBatchNetwork::run_int8_layer(int layer, const Eigen::MatrixXf& in, Eigen::MatrixXf& out) {
  const MoePackedWeights::Layer& packed = packed_->layers[static_cast<size_t>(layer)];
  const size_t stride = static_cast<size_t>(activation_stride_);
  const size_t column_values = static_cast<size_t>(int8_activation_size(packed.cols));
  const int limit = int8_activation_limit(packed.cols);
  // Every column's input once for all experts: 16-bit integers and their scale.
  for (int j = 0; j < batch_; ++j) {
    activation_scales_[static_cast<size_t>(j)] =
        quantize_activations(in.col(j).data(), packed.cols, limit,
                             activations_.data() + stride * static_cast<size_t>(j));
  }
  const size_t size = static_cast<size_t>(packed.rows) * static_cast<size_t>(packed.cols);
  const int count = static_cast<int>(column_counts_.size());
  for (int e = 0; e < count; ++e) {
    const int n = column_counts_[static_cast<size_t>(e)];
    if (n == 0) continue;
    const std::vector<int>& columns = columns_[static_cast<size_t>(e)];
    const int16_t* source = activations_.data();
    if (n != batch_) {
      for (int k = 0; k < n; ++k) {
        const int16_t* from =
            activations_.data() + stride * static_cast<size_t>(columns[static_cast<size_t>(k)]);
        std::copy(from, from + column_values,
                  gathered_activations_.data() + stride * static_cast<size_t>(k));
      }
      source = gathered_activations_.data();
    }
    gemm8_(packed.codes.data() + size * static_cast<size_t>(e),
           packed.scales.data() + static_cast<size_t>(e) * static_cast<size_t>(packed.rows),
           packed.rows, packed.cols, source, activation_stride_, n, product_.data(),
           static_cast<int>(product_.rows()), tile8_.data());
    for (int k = 0; k < n; ++k) {
      const int j = columns[static_cast<size_t>(k)];
      out.col(j).noalias() += (blend_(e, j) * activation_scales_[static_cast<size_t>(j)]) *
                              product_.col(k).head(packed.rows);
    }
  }
}

void MoeBatchNetwork::predict_batch(Eigen::Ref<const Eigen::MatrixXf> x,
                                    Eigen::Ref<Eigen::MatrixXf> y) {
  const MoeWeights& w = model_->weights;
  batch_ = static_cast<int>(std::min<Eigen::Index>(x.cols(), max_batch_));
  std::fill(column_counts_.begin(), column_counts_.end(), 0);
  const std::vector<DenseLayer>& gating =
      options_.weights == WeightPrecision::kFloat32 ? w.gating : packed_->rounded_gating;
  for (int j = 0; j < batch_; ++j) {
    gather_normalised(x.col(j), w, w.gating_inputs, gating_in_);
    gather_normalised(x.col(j), w, w.main_inputs, main_in_.col(j));
    compute_gate(gating, gating_in_, gating_h1_, gating_h2_, gate_);
    const int active = choose_experts(gate_, options_.skip_gate_below, blend_.col(j), active_);
    for (int k = 0; k < active; ++k) {
      const size_t e = static_cast<size_t>(active_[static_cast<size_t>(k)]);
      columns_[e][static_cast<size_t>(column_counts_[e]++)] = j;
    }
  }
  run_main_layer(0, main_in_, h1_);
  for (int j = 0; j < batch_; ++j) elu_in_place(h1_.col(j));
  run_main_layer(1, h1_, h2_);
  for (int j = 0; j < batch_; ++j) elu_in_place(h2_.col(j));
  run_main_layer(2, h2_, out_);
  for (int j = 0; j < batch_; ++j) {
    y.col(j).array() = out_.col(j).array() * w.output_std.array() + w.output_mean.array();
  }
}

int MoeBatchNetwork::active_expert_columns() const {
  int total = 0;
  for (int n : column_counts_) total += n;
  return total;
}

size_t MoeBatchNetwork::streamed_weight_bytes() const {
  const MoeWeights& w = model_->weights;
  size_t bytes = 0;
  for (const DenseLayer& layer : w.gating) {
    bytes += static_cast<size_t>(layer.weight.size() + layer.bias.size()) * sizeof(float);
  }
  int used = 0;
  for (int n : column_counts_) used += n > 0 ? 1 : 0;
  for (const ExpertLayer& layer : w.main) {
    bytes += static_cast<size_t>(used) * expert_bytes(layer.experts[0], options_.weights);
  }
  return bytes;
}

}  // namespace mib
