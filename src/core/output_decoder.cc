#include "mib/core/output_decoder.h"

#include <cmath>

#include "feature_frame.h"
#include "mib/core/rotation.h"

namespace mib {
namespace {

using internal::FeatureFrame;

// The yaw rotation facing the horizontal direction `d`; identity for a zero direction.
Quat yaw_facing(const Vec3& d) {
  if (!(d.x() * d.x() + d.z() * d.z() > 1e-24)) return Quat::Identity();
  return quat_from_yaw(std::atan2(d.x(), d.z()));
}

void get_key(const float* in, const FeatureFrame& frame, TrajectoryKey* key) {
  key->position = frame.point_to_world(internal::get_xz(in));
  const Vec3 direction = frame.direction_to_world(internal::get_xz(in + 2));
  key->direction =
      direction.squaredNorm() > 1e-24 ? Vec3(direction.normalized()) : frame.rotation.col(2);
  key->velocity = frame.direction_to_world(internal::get_xz(in + 4));
}

bool decode_root_block(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                       OutputBlock b, const RootTransform& frame_root, RootPrediction* out) {
  const FeatureBlock& block = layout.block(b);
  if (y.size() != layout.output_size() || !block.present()) return false;
  TrajectoryKey key;
  get_key(y.data() + block.offset, FeatureFrame(frame_root), &key);
  out->root.position = key.position;
  out->root.rotation = yaw_facing(key.direction);
  out->velocity = key.velocity;
  return true;
}

bool decode_keys(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y, OutputBlock b,
                 const RootTransform& frame_root, std::span<TrajectoryKey> keys) {
  const FeatureBlock& block = layout.block(b);
  if (y.size() != layout.output_size() || !block.present() ||
      keys.size() != static_cast<size_t>(kFutureKeys)) {
    return false;
  }
  const FeatureFrame frame(frame_root);
  for (int i = 0; i < kFutureKeys; ++i) {
    get_key(y.data() + block.offset + i * block.item_size, frame, &keys[i]);
  }
  return true;
}

}  // namespace

bool decode_root(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                 const RootTransform& current_root, RootPrediction* out) {
  return decode_root_block(layout, y, OutputBlock::kRoot, current_root, out);
}

bool decode_goal_root(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                      const RootTransform& target_root, RootPrediction* out) {
  return decode_root_block(layout, y, OutputBlock::kGoalRoot, target_root, out);
}

bool decode_trajectory(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                       const RootTransform& next_root, std::span<TrajectoryKey> keys) {
  return decode_keys(layout, y, OutputBlock::kTrajectory, next_root, keys);
}

bool decode_goal_trajectory(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                            const RootTransform& target_root, std::span<TrajectoryKey> keys) {
  return decode_keys(layout, y, OutputBlock::kGoalTrajectory, target_root, keys);
}

bool decode_key_styles(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                       std::span<float> styles) {
  const int s_count = layout.dims().styles;
  if (y.size() != layout.output_size() ||
      styles.size() != static_cast<size_t>(kPhaseUpdateKeys) * s_count) {
    return false;
  }
  const FeatureBlock& root_style = layout.block(OutputBlock::kRootStyle);
  const FeatureBlock& keys = layout.block(layout.key_style_block());
  for (int s = 0; s < s_count; ++s) styles[s] = y[root_style.offset + s];
  for (int i = 0; i < kFutureKeys; ++i) {
    for (int s = 0; s < s_count; ++s) {
      styles[(i + 1) * s_count + s] = y[keys.offset + i * keys.item_size + kRootValues + s];
    }
  }
  return true;
}

bool decode_posture(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                    const RootTransform& next_root, std::span<BoneState> bones) {
  const FeatureBlock& block = layout.block(OutputBlock::kPosture);
  if (y.size() != layout.output_size() || bones.size() != static_cast<size_t>(block.items)) {
    return false;
  }
  const FeatureFrame frame(next_root);
  for (int j = 0; j < block.items; ++j) {
    internal::get_bone(y.data() + block.offset + j * kBoneValues, frame, frame.origin, &bones[j]);
  }
  return true;
}

bool decode_goal_posture(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                         const TargetState& target, std::span<BoneState> bones) {
  const FeatureBlock& block = layout.block(OutputBlock::kGoalPosture);
  const int joints = layout.dims().joints;
  if (y.size() != layout.output_size() || !block.present() ||
      bones.size() != static_cast<size_t>(joints) ||
      target.bones.size() != static_cast<size_t>(joints)) {
    return false;
  }
  const FeatureFrame frame(target.root);
  for (int j = 0; j < joints; ++j) {
    internal::get_bone(y.data() + block.offset + j * kBoneValues, frame, target.bones[j].position,
                       &bones[j]);
  }
  return true;
}

bool decode_contacts(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                     std::span<float> contacts) {
  const FeatureBlock& block = layout.block(OutputBlock::kContacts);
  if (y.size() != layout.output_size() ||
      contacts.size() != static_cast<size_t>(layout.dims().contacts)) {
    return false;
  }
  for (size_t c = 0; c < contacts.size(); ++c) contacts[c] = y[block.offset + static_cast<int>(c)];
  return true;
}

bool decode_phase_update(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                         std::span<PhaseUpdate> updates) {
  const FeatureBlock& block = layout.block(OutputBlock::kPhaseUpdate);
  if (y.size() != layout.output_size() ||
      updates.size() != static_cast<size_t>(kPhaseUpdateKeys) * layout.dims().phase_channels) {
    return false;
  }
  for (size_t i = 0; i < updates.size(); ++i) {
    const float* item = y.data() + block.offset + 4 * i;
    updates[i] = PhaseUpdate{item[0], item[1], item[2], item[3]};
  }
  return true;
}

void apply_phase_update(const PhaseUpdate& update, double dt, float pull, PhaseSample* phase) {
  constexpr double kTwoPi = 6.283185307179586;
  const float frequency = std::abs(update.frequency);
  const float advanced = wrap_phase(phase->phase + frequency * dt);
  const float predicted = wrap_phase(std::atan2(update.x, update.y) / kTwoPi);
  phase->phase = wrap_phase(advanced + pull * phase_difference(advanced, predicted));
  phase->amplitude = std::abs(update.amplitude);
  phase->frequency = frequency;
}

}  // namespace mib
