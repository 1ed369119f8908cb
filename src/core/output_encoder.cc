#include "mib/core/output_encoder.h"

#include <cmath>

#include "feature_frame.h"

namespace mib {

using internal::FeatureFrame;

bool encode_output(const FeatureLayout& layout, const RootTransform& current_root,
                   const CharacterState& next, const TargetState& target,
                   Eigen::Ref<Eigen::VectorXf> y) {
  const FeatureDims& d = layout.dims();
  if (y.size() != layout.output_size() || !next.fits(d) ||
      static_cast<int>(target.bones.size()) != d.joints) {
    return false;
  }
  float* out = y.data();
  const FeatureFrame current_frame(current_root);
  const FeatureFrame next_frame(next.root);
  const FeatureFrame target_frame(target.root);
  const Vec3 next_forward = next.root.forward();

  internal::put_root(out + layout.block(OutputBlock::kRoot).offset, current_frame,
                     next.root.position, next_forward, next.root_velocity);
  if (d.goal_outputs) {
    internal::put_root(out + layout.block(OutputBlock::kGoalRoot).offset, target_frame,
                       next.root.position, next_forward, next.root_velocity);
  }
  const FeatureBlock& root_style = layout.block(OutputBlock::kRootStyle);
  for (int s = 0; s < d.styles; ++s) {
    out[root_style.offset + s] = next.trajectory.styles[kTrajectoryPivot * d.styles + s];
  }

  const OutputBlock style_block = layout.key_style_block();
  for (const OutputBlock b : {OutputBlock::kTrajectory, OutputBlock::kGoalTrajectory}) {
    const FeatureBlock& block = layout.block(b);
    if (!block.present()) continue;
    const FeatureFrame& frame = b == OutputBlock::kTrajectory ? next_frame : target_frame;
    for (int i = 0; i < kFutureKeys; ++i) {
      const int k = kFirstFutureKey + i;
      const TrajectoryKey& key = next.trajectory.keys[k];
      float* item = out + block.offset + i * block.item_size;
      internal::put_root(item, frame, key.position, key.direction, key.velocity);
      if (b == style_block) {
        for (int s = 0; s < d.styles; ++s) {
          item[kRootValues + s] = next.trajectory.styles[k * d.styles + s];
        }
      }
    }
  }

  const FeatureBlock& posture = layout.block(OutputBlock::kPosture);
  const FeatureBlock& goal_posture = layout.block(OutputBlock::kGoalPosture);
  for (int j = 0; j < d.joints; ++j) {
    internal::put_bone(out + posture.offset + j * kBoneValues, next_frame, next_frame.origin,
                       next.bones[j]);
    if (d.goal_outputs) {
      internal::put_bone(out + goal_posture.offset + j * kBoneValues, target_frame,
                         target.bones[j].position, next.bones[j]);
    }
  }

  const FeatureBlock& contacts = layout.block(OutputBlock::kContacts);
  for (int c = 0; c < d.contacts; ++c) {
    out[contacts.offset + c] = next.contacts[kTrajectoryPivot * d.contacts + c];
  }

  constexpr double kTwoPi = 6.283185307179586;
  const FeatureBlock& update = layout.block(OutputBlock::kPhaseUpdate);
  for (int i = 0; i < kPhaseUpdateKeys * d.phase_channels; ++i) {
    const PhaseSample& s = next.phases[kFirstPhaseUpdateKey * d.phase_channels + i];
    const double angle = kTwoPi * s.phase;
    float* item = out + update.offset + 4 * i;
    item[0] = static_cast<float>(s.amplitude * std::sin(angle));
    item[1] = static_cast<float>(s.amplitude * std::cos(angle));
    item[2] = s.amplitude;
    item[3] = s.frequency;
  }
  return true;
}

}  // namespace mib
