// validate_model: the consistency rules every loaded or exported model must satisfy.
#include <string>

#include "mib/runtime/model.h"

namespace mib {
namespace {

std::string shape_text(long long rows, long long cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

// Layer `name` must map `in` values to `out`.
std::string check_dense(const DenseLayer& layer, long long in, long long out,
                        const std::string& name) {
  if (layer.weight.rows() != out || layer.weight.cols() != in) {
    return name + ": weight is " + shape_text(layer.weight.rows(), layer.weight.cols()) +
           ", expected " + shape_text(out, in);
  }
  if (layer.bias.size() != out) {
    return name + ": bias has " + std::to_string(layer.bias.size()) + " values, expected " +
           std::to_string(out);
  }
  if (!layer.weight.allFinite() || !layer.bias.allFinite()) return name + ": not finite";
  return "";
}

// Indices must be increasing and inside [0, size).
std::string check_indices(const std::vector<int>& indices, int size, const std::string& name) {
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] < 0 || indices[i] >= size || (i > 0 && indices[i] <= indices[i - 1])) {
      return name + ": index " + std::to_string(indices[i]) + " at position " + std::to_string(i) +
             " is not increasing inside 0.." + std::to_string(size - 1);
    }
  }
  return "";
}

}  // namespace

std::string validate_model(const RuntimeModel& model) {
  if (std::string e = model.skeleton.validate(); !e.empty()) return "skeleton: " + e;
  const FeatureLayout layout(model.dims);
  const int in = layout.input_size();
  const int out = layout.output_size();
  const int joints = model.dims.joints;
  if (static_cast<int>(model.bones.size()) != joints ||
      static_cast<int>(model.bone_joints.size()) != joints) {
    return "the layout has " + std::to_string(joints) + " bones, the model names " +
           std::to_string(model.bones.size());
  }
  for (int b = 0; b < joints; ++b) {
    const int j = model.bone_joints[b];
    if (j < 0 || j >= model.skeleton.num_joints() ||
        model.skeleton.joint(j).name != model.bones[b]) {
      return "bone " + model.bones[b] + " is not joint " + std::to_string(j) + " of the skeleton";
    }
  }
  if (static_cast<int>(model.contacts.size()) != model.dims.contacts) {
    return "the layout has " + std::to_string(model.dims.contacts) + " contacts, the model names " +
           std::to_string(model.contacts.size());
  }
  if (static_cast<int>(model.style_labels.size()) != model.dims.styles) {
    return "the layout has " + std::to_string(model.dims.styles) + " styles, the model names " +
           std::to_string(model.style_labels.size());
  }
  const MoeWeights& w = model.weights;
  if (w.input_mean.size() != in || w.input_std.size() != in || w.output_mean.size() != out ||
      w.output_std.size() != out) {
    return "normalisation statistics do not have the layout's sizes (" + std::to_string(in) +
           " / " + std::to_string(out) + ")";
  }
  if ((w.input_std.array() <= 0.0f).any() || (w.output_std.array() <= 0.0f).any() ||
      !w.input_mean.allFinite() || !w.output_mean.allFinite() || !w.input_std.allFinite() ||
      !w.output_std.allFinite()) {
    return "normalisation statistics must be finite with positive deviations";
  }
  if (std::string e = check_indices(w.gating_inputs, in, "gating inputs"); !e.empty()) return e;
  if (std::string e = check_indices(w.main_inputs, in, "main inputs"); !e.empty()) return e;
  if (w.main_inputs.empty()) return "the main network reads no inputs";
  if (w.main.size() != 3) {
    return "the main network has " + std::to_string(w.main.size()) + " layers, expected 3";
  }
  const int experts = w.experts();
  if (experts < 1) return "the main network has no experts";
  const long long hidden = w.main[0].experts[0].weight.rows();
  const long long main_in[3] = {static_cast<long long>(w.main_inputs.size()), hidden, hidden};
  const long long main_out[3] = {hidden, hidden, out};
  for (int l = 0; l < 3; ++l) {
    if (static_cast<int>(w.main[l].experts.size()) != experts) {
      return "main layer " + std::to_string(l) + " has " +
             std::to_string(w.main[l].experts.size()) + " experts, expected " +
             std::to_string(experts);
    }
    for (int e = 0; e < experts; ++e) {
      const std::string name = "main layer " + std::to_string(l) + " expert " + std::to_string(e);
      if (std::string m = check_dense(w.main[l].experts[e], main_in[l], main_out[l], name);
          !m.empty()) {
        return m;
      }
    }
  }
  if (experts == 1) {
    if (!w.gating.empty()) return "a single expert needs no gating network";
    return "";
  }
  if (w.gating.size() != 3) {
    return "the gating network has " + std::to_string(w.gating.size()) + " layers, expected 3";
  }
  if (w.gating_inputs.empty()) return "the gating network reads no inputs";
  const long long gating_hidden = w.gating[0].weight.rows();
  const long long gate_in[3] = {static_cast<long long>(w.gating_inputs.size()), gating_hidden,
                                gating_hidden};
  const long long gate_out[3] = {gating_hidden, gating_hidden, experts};
  for (int l = 0; l < 3; ++l) {
    if (std::string m =
            check_dense(w.gating[l], gate_in[l], gate_out[l], "gating layer " + std::to_string(l));
        !m.empty()) {
      return m;
    }
  }
  return "";
}

}  // namespace mib
