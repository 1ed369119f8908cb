// round_weights() and the names of the weight precisions (model.h).
#include "weight_precision.h"

#include <string_view>

#include "mib/runtime/model.h"

namespace mib {
void round_weights(WeightPrecision precision, RuntimeModel* model) {
  model->precision = precision;
  if (precision == WeightPrecision::kFloat32) return;
  for (DenseLayer& layer : model->weights.gating) round_matrix(precision, &layer.weight);
  for (ExpertLayer& layer : model->weights.main) {
    for (DenseLayer& expert : layer.experts) round_matrix(precision, &expert.weight);
  }
}

const char* precision_name(WeightPrecision precision) {
  switch (precision) {
    case WeightPrecision::kFloat32:
      return "float32";
    case WeightPrecision::kFloat16:
      return "float16";
    case WeightPrecision::kBFloat16:
      return "bfloat16";
    case WeightPrecision::kInt8:
      return "int8";
  }
  return "unknown";
}

bool precision_from_name(std::string_view name, WeightPrecision* precision) {
  for (WeightPrecision p : {WeightPrecision::kFloat32, WeightPrecision::kFloat16,
                            WeightPrecision::kBFloat16, WeightPrecision::kInt8}) {
    if (name == precision_name(p)) {
      *precision = p;
      return true;
    }
  }
  return false;
}

}  // namespace mib
