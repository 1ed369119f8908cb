// Private helpers for the weight precisions of model.h: file codes, sizes and the one rounding
// rule shared by the file writer, round_weights() and the network's 16-bit and int8 weight copies.
#ifndef MIB_SRC_RUNTIME_WEIGHT_PRECISION_H_
#define MIB_SRC_RUNTIME_WEIGHT_PRECISION_H_

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "mib/runtime/float16.h"
#include "mib/runtime/model.h"

namespace mib {

// The code stored in the file header (docs/model_format.md).
inline uint32_t precision_code(WeightPrecision p) { return static_cast<uint32_t>(p); }
inline bool precision_from_code(uint32_t code, WeightPrecision* p) {
  if (code > static_cast<uint32_t>(WeightPrecision::kInt8)) return false;
  *p = static_cast<WeightPrecision>(code);
  return true;
}

// Bytes per stored weight (int8 rows also store one float32 range each).
inline size_t precision_bytes(WeightPrecision p) {
  return p == WeightPrecision::kFloat32 ? 4 : p == WeightPrecision::kInt8 ? 1 : 2;
}

// A 16-bit precision's bits for `value` (p must be kFloat16 or kBFloat16), and back.
inline uint16_t narrow_weight(float value, WeightPrecision p) {
  return p == WeightPrecision::kFloat16 ? float_to_fp16(value) : float_to_bf16(value);
}
inline float widen_weight(uint16_t bits, WeightPrecision p) {
  return p == WeightPrecision::kFloat16 ? fp16_to_float(bits) : bf16_to_float(bits);
}

// int8 rows: the range m of a row is its largest magnitude, a code q in [-127, 127] stands for
// q * m / 127. Both directions compute in double, so the row's largest weight comes back exactly
// (127 * m / 127 = m) and quantising a quantised row changes nothing. A row of zeros has range 0.
inline constexpr int kInt8MaxCode = 127;

template <typename Row>
float int8_row_range(const Row& row) {
  float range = 0.0f;
  for (Eigen::Index c = 0; c < row.size(); ++c) {
    const float magnitude = std::fabs(row[c]);
    range = magnitude > range ? magnitude : range;  // NaN is passed over
  }
  return range;
}

inline int8_t int8_code(float value, float range) {
  if (!(range > 0.0f)) return 0;
  double v = std::round(static_cast<double>(value) * kInt8MaxCode / static_cast<double>(range));
  if (std::isnan(v)) return 0;
  v = std::fmin(std::fmax(v, -kInt8MaxCode), kInt8MaxCode);
  return static_cast<int8_t>(static_cast<int>(v));
}

inline float int8_value(int8_t code, float range) {
  return static_cast<float>(static_cast<double>(code) * static_cast<double>(range) / kInt8MaxCode);
}

// What the int8 kernels multiply a row's integer dot product by: range / 127.
inline float int8_scale(float range) {
  return static_cast<float>(static_cast<double>(range) / kInt8MaxCode);
}

// `value` as a 16-bit precision or float32 stores it (int8 needs the row: round_matrix).
inline float round_weight(float value, WeightPrecision p) {
  return p == WeightPrecision::kFloat32 ? value : widen_weight(narrow_weight(value, p), p);
}

// Every value of `weight` as `p` stores it.
inline void round_matrix(WeightPrecision p, Eigen::MatrixXf* weight) {
  if (p == WeightPrecision::kInt8) {
    for (Eigen::Index r = 0; r < weight->rows(); ++r) {
      const float range = int8_row_range(weight->row(r));
      for (Eigen::Index c = 0; c < weight->cols(); ++c) {
        (*weight)(r, c) = int8_value(int8_code((*weight)(r, c), range), range);
      }
    }
    return;
  }
  float* data = weight->data();
  for (Eigen::Index i = 0; i < weight->size(); ++i) data[i] = round_weight(data[i], p);
}

}  // namespace mib

#endif  // MIB_SRC_RUNTIME_WEIGHT_PRECISION_H_
