// Private helpers for the weight precisions of model.h: file codes, sizes and the one rounding
// rule shared by the file writer, round_weights() and the network's 16-bit weight copies.
#ifndef MIB_SRC_RUNTIME_WEIGHT_PRECISION_H_
#define MIB_SRC_RUNTIME_WEIGHT_PRECISION_H_

#include <cstddef>
#include <cstdint>

#include "mib/runtime/float16.h"
#include "mib/runtime/model.h"

namespace mib {

// The code stored in the file header (docs/model_format.md).
inline uint32_t precision_code(WeightPrecision p) { return static_cast<uint32_t>(p); }
inline bool precision_from_code(uint32_t code, WeightPrecision* p) {
  if (code > static_cast<uint32_t>(WeightPrecision::kBFloat16)) return false;
  *p = static_cast<WeightPrecision>(code);
  return true;
}

// Bytes per stored weight.
inline size_t precision_bytes(WeightPrecision p) { return p == WeightPrecision::kFloat32 ? 4 : 2; }

// A 16-bit precision's bits for `value` (p must not be kFloat32), and back.
inline uint16_t narrow_weight(float value, WeightPrecision p) {
  return p == WeightPrecision::kFloat16 ? float_to_fp16(value) : float_to_bf16(value);
}
inline float widen_weight(uint16_t bits, WeightPrecision p) {
  return p == WeightPrecision::kFloat16 ? fp16_to_float(bits) : bf16_to_float(bits);
}

// `value` as `p` stores it.
inline float round_weight(float value, WeightPrecision p) {
  return p == WeightPrecision::kFloat32 ? value : widen_weight(narrow_weight(value, p), p);
}

// Every value of `weight` as `p` stores it.
inline void round_matrix(WeightPrecision p, Eigen::MatrixXf* weight) {
  float* data = weight->data();
  for (Eigen::Index i = 0; i < weight->size(); ++i) data[i] = round_weight(data[i], p);
}

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_WEIGHT_PRECISION_H_
