// Private: the pieces of the mixture-of-experts network shared by MoeNetwork (one input per call)
// and MoeBatchNetwork (many): normalisation, the gating network, the choice of experts, and the
// 16-bit weight copies, which networks share (read-only) so that copies of a network and the
// networks of a crowd keep one copy per model.
#ifndef MIB_SRC_RUNTIME_MOE_COMMON_H_
#define MIB_SRC_RUNTIME_MOE_COMMON_H_

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "mib/runtime/model.h"
#include "weight_precision.h"

namespace mib {

// The main network's matrices in a row-major copy, one layer per entry: expert e's rows x cols
// matrix starts at e * rows * cols. 16-bit bits (`bits`), int8 codes (`codes`, with `scales`:
// expert e's rows start at e * rows) or float32 values (`values`, for the batch kernels, which
// read rows), and the gating network rounded to the same precision.
struct MoePackedWeights {
  struct Layer {
    int rows = 0;
    int cols = 0;
    std::vector<uint16_t> bits;
    std::vector<float> values;
    // kInt8CodePadding zero bytes follow the last row: the int8 kernels read whole vectors.
    std::vector<int8_t> codes;
    std::vector<float> scales;  // per row: range / 127 (weight_precision.h)
  };
  WeightPrecision precision = WeightPrecision::kFloat32;
  std::array<Layer, 3> layers;
  std::vector<DenseLayer> rounded_gating;  // 16-bit and int8 precisions only
};

// The int8 kernels read rows in whole vectors of up to 64 codes, past a row's end into the next
// row (or this padding), where the activations they multiply are zero.
inline constexpr size_t kInt8CodePadding = 64;

// The copy of `model`'s main matrices in `precision` (16-bit bits, int8 codes, or float32
// values).
MoePackedWeights pack_weights(const RuntimeModel& model, WeightPrecision precision);

// Bytes of one expert's weights (in `precision`; int8 with its row scales) and float32 bias.
inline size_t expert_bytes(const DenseLayer& expert, WeightPrecision precision) {
  const size_t rows = static_cast<size_t>(expert.weight.rows());
  const size_t weights = static_cast<size_t>(expert.weight.size());
  return weights * precision_bytes(precision) +
         rows * sizeof(float) * (precision == WeightPrecision::kInt8 ? 2 : 1);
}

inline void elu_in_place(Eigen::Ref<Eigen::VectorXf> v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (v[i] < 0.0f) v[i] = std::expm1(v[i]);
  }
}

// The normalised inputs x~[indices].
inline void gather_normalised(const Eigen::Ref<const Eigen::VectorXf>& x, const MoeWeights& w,
                              const std::vector<int>& indices, Eigen::Ref<Eigen::VectorXf> out) {
  for (size_t i = 0; i < indices.size(); ++i) {
    const int k = indices[i];
    out[static_cast<Eigen::Index>(i)] = (x[k] - w.input_mean[k]) / w.input_std[k];
  }
}

// The gating network's softmax for the gating inputs `in` (ones without a gating network);
// `h1` and `h2` are scratch of the hidden size.
void compute_gate(const std::vector<DenseLayer>& gating, const Eigen::VectorXf& in,
                  Eigen::VectorXf& h1, Eigen::VectorXf& h2, Eigen::VectorXf& gate);

// The blend weights for `gate`: experts below `threshold` (except the largest) get 0 and the
// others share their weight in proportion. Writes the indices of the kept experts, in increasing
// order, to `active` and returns how many.
int choose_experts(const Eigen::VectorXf& gate, float threshold, Eigen::Ref<Eigen::VectorXf> blend,
                   std::vector<int>& active);

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_MOE_COMMON_H_
