// Random but well-formed RuntimeModels for the runtime tests and benchmarks.
//
// The character is a small tree of joints (bones first, then one extra leaf), the gating network
// reads the phase block and the main network everything else, as the trainer arranges them.
// Weights are uniform with unit-variance pre-activations, so outputs are of order one.
#ifndef MIB_TESTS_RUNTIME_MODEL_TEST_SUPPORT_H_
#define MIB_TESTS_RUNTIME_MODEL_TEST_SUPPORT_H_

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "mib/core/feature_layout.h"
#include "mib/runtime/model.h"

namespace mib::test {

struct TestModelShape {
  FeatureDims dims{.joints = 3, .contacts = 2, .phase_channels = 2, .styles = 0};
  int experts = 4;
  // Not multiples of 4, 8 or 16, so that every kernel's tail code runs.
  int hidden = 19;
  int gating_hidden = 7;
  // Spread of the gating's last-layer biases: 0 gives gates near uniform, a few units gives a
  // few dominant experts as trained networks have.
  float gate_bias_spread = 0.0f;
};

inline Skeleton make_test_skeleton(int bones, std::mt19937& rng) {
  std::uniform_real_distribution<double> offset(-10.0, 10.0);
  std::vector<Joint> joints(static_cast<size_t>(bones + 1));
  for (int j = 0; j <= bones; ++j) {
    Joint& joint = joints[static_cast<size_t>(j)];
    joint.name = j == 0 ? "Hips" : "Joint" + std::to_string(j);
    joint.parent = j == 0 ? -1 : (j - 1) / 2;
    joint.offset = j == 0 ? Vec3(0.0, 90.0, 0.0) : Vec3(offset(rng), offset(rng), offset(rng));
    if (j == 0) {
      joint.channels = {Channel::kXposition, Channel::kYposition, Channel::kZposition,
                        Channel::kZrotation, Channel::kYrotation, Channel::kXrotation};
    } else {
      joint.channels = {Channel::kZrotation, Channel::kXrotation, Channel::kYrotation};
    }
    if (2 * j + 1 > bones) joint.end_site = Vec3(offset(rng), offset(rng), offset(rng));
  }
  return Skeleton(std::move(joints));
}

inline DenseLayer make_test_layer(int out, int in, std::mt19937& rng) {
  const float bound = std::sqrt(3.0f / static_cast<float>(in));
  std::uniform_real_distribution<float> weight(-bound, bound);
  std::uniform_real_distribution<float> bias(-0.5f, 0.5f);
  DenseLayer layer;
  layer.weight.resize(out, in);
  for (Eigen::Index i = 0; i < layer.weight.size(); ++i) layer.weight.data()[i] = weight(rng);
  layer.bias.resize(out);
  for (Eigen::Index i = 0; i < out; ++i) layer.bias[i] = bias(rng);
  return layer;
}

inline Eigen::VectorXf make_test_vector(int size, float low, float high, std::mt19937& rng) {
  std::uniform_real_distribution<float> value(low, high);
  Eigen::VectorXf v(size);
  for (int i = 0; i < size; ++i) v[i] = value(rng);
  return v;
}

inline RuntimeModel make_test_model(const TestModelShape& shape, uint32_t seed = 1) {
  std::mt19937 rng(seed);
  RuntimeModel model;
  model.dims = shape.dims;
  const int bones = shape.dims.joints;
  model.skeleton = make_test_skeleton(bones, rng);
  for (int b = 0; b < bones; ++b) {
    model.bones.push_back(model.skeleton.joint(b).name);
    model.bone_joints.push_back(b);
  }
  for (int c = 0; c < shape.dims.contacts; ++c)
    model.contacts.push_back("Contact" + std::to_string(c));
  for (int s = 0; s < shape.dims.styles; ++s)
    model.style_labels.push_back("Style" + std::to_string(s));

  SkeletonProfile& profile = model.profile;
  profile.name = "test-biped";
  profile.root_bone = "Hips";
  profile.facing = FacingMethod::kNeckHips;
  profile.left_hip = "Joint1";
  profile.right_hip = "Joint2";
  profile.left_shoulder = "Joint3";
  profile.right_shoulder = "Joint4";
  profile.neck = "Joint1";
  profile.contacts = {{"Joint2", true, 0.05, 0.7}, {"Joint3", false, 0.125, 1.25}};
  profile.mirror_pairs = {{"Joint1", "Joint2"}, {"Joint3", "Joint4"}};
  profile.mirror_axis = 2;
  profile.unit_scale = 0.0254;
  profile.frame_rate = 60.0;

  const FeatureLayout layout(shape.dims);
  const FeatureBlock& phases = layout.block(InputBlock::kPhases);
  MoeWeights& w = model.weights;
  for (int i = 0; i < layout.input_size(); ++i) {
    (i >= phases.offset && i < phases.end() ? w.gating_inputs : w.main_inputs).push_back(i);
  }
  if (shape.experts == 1) w.gating_inputs.clear();
  w.input_mean = make_test_vector(layout.input_size(), -2.0f, 2.0f, rng);
  w.input_std = make_test_vector(layout.input_size(), 0.5f, 2.0f, rng);
  w.output_mean = make_test_vector(layout.output_size(), -2.0f, 2.0f, rng);
  w.output_std = make_test_vector(layout.output_size(), 0.5f, 2.0f, rng);
  if (shape.experts > 1) {
    const int gin = static_cast<int>(w.gating_inputs.size());
    w.gating.push_back(make_test_layer(shape.gating_hidden, gin, rng));
    w.gating.push_back(make_test_layer(shape.gating_hidden, shape.gating_hidden, rng));
    w.gating.push_back(make_test_layer(shape.experts, shape.gating_hidden, rng));
    std::normal_distribution<float> spread(0.0f, shape.gate_bias_spread);
    if (shape.gate_bias_spread > 0.0f) {
      for (int e = 0; e < shape.experts; ++e) w.gating[2].bias[e] = spread(rng);
    }
  }
  const int main_in[3] = {static_cast<int>(w.main_inputs.size()), shape.hidden, shape.hidden};
  const int main_out[3] = {shape.hidden, shape.hidden, layout.output_size()};
  w.main.resize(3);
  for (int l = 0; l < 3; ++l) {
    for (int e = 0; e < shape.experts; ++e) {
      w.main[l].experts.push_back(make_test_layer(main_out[l], main_in[l], rng));
    }
  }
  model.metadata_json = R"({"seed": )" + std::to_string(seed) + R"(, "note": "test model"})";
  return model;
}

// A raw input of order one in normalised units.
inline Eigen::VectorXf make_test_input(const RuntimeModel& model, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> z(0.0f, 1.0f);
  const MoeWeights& w = model.weights;
  Eigen::VectorXf x(w.input_mean.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = w.input_mean[i] + w.input_std[i] * z(rng);
  return x;
}

}  // namespace mib::test

#endif  // MIB_TESTS_RUNTIME_MODEL_TEST_SUPPORT_H_
