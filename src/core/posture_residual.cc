#include "mib/core/posture_residual.h"

#include <cassert>
#include <cstddef>

namespace mib {
namespace {

void add_posture(const FeatureLayout& layout, std::span<const float> x, std::span<float> y,
                 float sign) {
  const FeatureBlock& in = layout.block(InputBlock::kPosture);
  const FeatureBlock& out = layout.block(OutputBlock::kPosture);
  assert(in.size() == out.size());
  assert(static_cast<int>(x.size()) == layout.input_size());
  assert(static_cast<int>(y.size()) == layout.output_size());
  const float* from = x.data() + in.offset;
  float* to = y.data() + out.offset;
  for (int i = 0; i < out.size(); ++i) to[i] += sign * from[i];
}

}  // namespace

void to_posture_residual(const FeatureLayout& layout, std::span<const float> x,
                         std::span<float> y) {
  add_posture(layout, x, y, -1.0f);
}

void from_posture_residual(const FeatureLayout& layout, std::span<const float> x,
                           std::span<float> y) {
  add_posture(layout, x, y, 1.0f);
}

}  // namespace mib
