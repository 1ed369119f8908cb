// A random model of the test biped (tests/core/test_clips.h) for the controller tests: the
// network's weights are random, its normalisation statistics come from real encodings of a
// walking clip, and its last layer is damped so that predictions stay near plausible poses.
#ifndef MIB_TESTS_RUNTIME_CONTROLLER_TEST_SUPPORT_H_
#define MIB_TESTS_RUNTIME_CONTROLLER_TEST_SUPPORT_H_

#include <Eigen/Core>
#include <vector>

#include "core/feature_test_support.h"
#include "core/test_clips.h"
#include "mib/core/character_state.h"
#include "mib/core/training_sample.h"
#include "runtime/model_test_support.h"

namespace mib::test {

inline constexpr int kBipedPhaseChannels = 2;
inline constexpr int kBipedStyles = 2;

// A walker whose legs swing, so contacts and velocities vary.
inline Clip make_swinging_walker(int frames, double fps) {
  Clip clip = make_straight_walker(frames, fps);
  const int left = clip.skeleton.find("LeftUpLeg");
  const int right = clip.skeleton.find("RightUpLeg");
  for (int f = 0; f < frames; ++f) {
    const double angle = 0.4 * std::sin(2.0 * kPi * 1.5 * f / fps);
    clip.frames[static_cast<size_t>(f)].rotations[static_cast<size_t>(left)] =
        quat_from_axis_angle(0, angle);
    clip.frames[static_cast<size_t>(f)].rotations[static_cast<size_t>(right)] =
        quat_from_axis_angle(0, -angle);
  }
  return clip;
}

inline RuntimeModel make_biped_model(uint32_t seed = 3, int experts = 3) {
  const SkeletonProfile profile = biped_feature_profile();
  const Clip clip = make_swinging_walker(120, 30.0);
  const MotionSequence sequence = build_sequence(clip, profile);
  const std::vector<int> bones = feature_bones(sequence.clip.skeleton, 0);
  TestModelShape shape;
  shape.dims = FeatureDims{.joints = static_cast<int>(bones.size()),
                           .contacts = static_cast<int>(profile.contacts.size()),
                           .phase_channels = kBipedPhaseChannels,
                           .styles = kBipedStyles};
  shape.experts = experts;
  RuntimeModel model = make_test_model(shape, seed);
  model.skeleton = clip.skeleton;
  model.profile = profile;
  model.bones.clear();
  for (int j : bones) model.bones.push_back(clip.skeleton.joint(j).name);
  model.bone_joints = bones;
  model.contacts.clear();
  for (const ContactBone& c : profile.contacts) model.contacts.push_back(c.bone);

  // Statistics of real samples.
  const FeatureLayout layout(shape.dims);
  TrainingSampleEncoder encoder(layout, bones);
  const PhaseSeries phases = make_phases(sequence.num_frames(), kBipedPhaseChannels, 30.0);
  const std::vector<float> style = {1.0f, 0.0f};
  Eigen::MatrixXd xs(layout.input_size(), 0), ys(layout.output_size(), 0);
  Eigen::VectorXf x(layout.input_size()), y(layout.output_size());
  for (int f = 0; f + 31 < sequence.num_frames(); f += 3) {
    if (!encoder.encode(sequence, &phases, style, f, 30.0, x, y)) continue;
    xs.conservativeResize(Eigen::NoChange, xs.cols() + 1);
    ys.conservativeResize(Eigen::NoChange, ys.cols() + 1);
    xs.col(xs.cols() - 1) = x.cast<double>();
    ys.col(ys.cols() - 1) = y.cast<double>();
  }
  auto stats = [](const Eigen::MatrixXd& m, Eigen::VectorXf* mean, Eigen::VectorXf* std) {
    const Eigen::VectorXd mu = m.rowwise().mean();
    const Eigen::VectorXd sd =
        ((m.colwise() - mu).array().square().rowwise().mean()).sqrt().max(1e-2).matrix();
    *mean = mu.cast<float>();
    *std = sd.cast<float>();
  };
  stats(xs, &model.weights.input_mean, &model.weights.input_std);
  stats(ys, &model.weights.output_mean, &model.weights.output_std);
  for (DenseLayer& e : model.weights.main[2].experts) {
    e.weight *= 0.05f;
    e.bias *= 0.05f;
  }
  return model;
}

}  // namespace mib::test

#endif  // MIB_TESTS_RUNTIME_CONTROLLER_TEST_SUPPORT_H_
