#include "mib/core/input_encoder.h"

#include <cmath>

#include "feature_frame.h"

namespace mib {

using internal::FeatureFrame;

bool encode_input(const FeatureLayout& layout, const CharacterState& current,
                  const TrajectoryState& trajectory, const TargetState& target,
                  double time_to_target, Eigen::Ref<Eigen::VectorXf> x) {
  const FeatureDims& d = layout.dims();
  if (x.size() != layout.input_size() || !current.fits(d) ||
      trajectory.styles.size() != static_cast<size_t>(kFeatureKeys) * d.styles ||
      static_cast<int>(target.bones.size()) != d.joints) {
    return false;
  }
  float* out = x.data();

  const FeatureFrame target_frame(target.root);
  const FeatureBlock& traj = layout.block(InputBlock::kTrajectory);
  for (int k = 0; k < kFeatureKeys; ++k) {
    float* item = out + traj.offset + k * traj.item_size;
    const TrajectoryKey& key = trajectory.keys[k];
    internal::put_root(item, target_frame, key.position, key.direction, key.velocity);
    item[kRootValues] = static_cast<float>(time_to_target - trajectory_key_time(k));
    for (int s = 0; s < d.styles; ++s)
      item[kRootValues + 1 + s] = trajectory.styles[k * d.styles + s];
  }

  const FeatureFrame root_frame(current.root);
  const FeatureBlock& posture = layout.block(InputBlock::kPosture);
  const FeatureBlock& target_pose = layout.block(InputBlock::kTarget);
  for (int j = 0; j < d.joints; ++j) {
    internal::put_bone(out + posture.offset + j * kBoneValues, root_frame, root_frame.origin,
                       current.bones[j]);
    internal::put_bone(out + target_pose.offset + j * kBoneValues, root_frame, root_frame.origin,
                       target.bones[j]);
  }

  const FeatureBlock& contacts = layout.block(InputBlock::kContacts);
  for (int i = 0; i < contacts.size(); ++i) out[contacts.offset + i] = current.contacts[i];

  constexpr double kTwoPi = 6.283185307179586;
  const FeatureBlock& phases = layout.block(InputBlock::kPhases);
  for (int i = 0; i < kFeatureKeys * d.phase_channels; ++i) {
    const PhaseSample& s = current.phases[i];
    const double angle = kTwoPi * s.phase;
    out[phases.offset + 2 * i] = static_cast<float>(s.amplitude * std::sin(angle));
    out[phases.offset + 2 * i + 1] = static_cast<float>(s.amplitude * std::cos(angle));
  }
  return true;
}

}  // namespace mib
