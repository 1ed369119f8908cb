#include "mib/core/character_state.h"

#include <algorithm>
#include <cmath>

#include "mib/core/rotation.h"

namespace mib {

void CharacterState::resize(const FeatureDims& dims) {
  bones.resize(dims.joints);
  trajectory.styles.assign(static_cast<size_t>(kFeatureKeys) * dims.styles, 0.0f);
  contacts.assign(static_cast<size_t>(kContactKeys) * dims.contacts, 0.0f);
  phases.assign(static_cast<size_t>(kFeatureKeys) * dims.phase_channels, PhaseSample{});
}

bool CharacterState::fits(const FeatureDims& dims) const {
  return static_cast<int>(bones.size()) == dims.joints &&
         trajectory.styles.size() == static_cast<size_t>(kFeatureKeys) * dims.styles &&
         contacts.size() == static_cast<size_t>(kContactKeys) * dims.contacts &&
         phases.size() == static_cast<size_t>(kFeatureKeys) * dims.phase_channels;
}

std::vector<int> feature_bones(const Skeleton& skeleton, int root_joint) {
  std::vector<int> bones;
  if (root_joint < 0 || root_joint >= skeleton.num_joints()) return bones;
  // Parents come before children, so one pass marks the whole subtree.
  std::vector<bool> inside(skeleton.num_joints(), false);
  for (int j = root_joint; j < skeleton.num_joints(); ++j) {
    const int parent = skeleton.joint(j).parent;
    inside[j] = j == root_joint || (parent >= 0 && inside[parent]);
    if (inside[j]) bones.push_back(j);
  }
  return bones;
}

int key_frame(int frame, int key, double fps) {
  return frame + static_cast<int>(std::lround(trajectory_key_time(key) * fps));
}

void bone_states_at_frame(const MotionSequence& sequence, std::span<const int> bone_joints,
                          int frame, std::span<BoneState> out) {
  const int n = sequence.num_frames();
  const double fps = sequence.fps();
  // Backward difference, forward on the first frame; a one-frame clip stands still.
  const int a = frame > 0 ? frame - 1 : 0;
  const int b = frame > 0 ? frame : std::min(1, n - 1);
  const GlobalPose& pose = sequence.poses[frame];
  for (size_t i = 0; i < bone_joints.size() && i < out.size(); ++i) {
    const int j = bone_joints[i];
    const ForwardUp axes = forward_up_from_quat(pose.rotations[j]);
    BoneState& bone = out[i];
    bone.position = pose.positions[j];
    bone.forward = axes.forward;
    bone.up = axes.up;
    bone.velocity = (sequence.poses[b].positions[j] - sequence.poses[a].positions[j]) * fps;
  }
}

bool target_state_at_frame(const MotionSequence& sequence, std::span<const int> bone_joints,
                           int frame, TargetState* out) {
  if (frame < 0 || frame >= sequence.num_frames() || out->bones.size() != bone_joints.size()) {
    return false;
  }
  out->root = sequence.roots.roots[frame];
  bone_states_at_frame(sequence, bone_joints, frame, out->bones);
  return true;
}

bool character_state_at_frame(const MotionSequence& sequence, std::span<const int> bone_joints,
                              const PhaseSeries* phases, std::span<const float> style, int frame,
                              CharacterState* out) {
  const int n = sequence.num_frames();
  const int joints = static_cast<int>(out->bones.size());
  const int styles = static_cast<int>(out->trajectory.styles.size()) / kFeatureKeys;
  const int sensors = static_cast<int>(out->contacts.size()) / kContactKeys;
  const int channels = static_cast<int>(out->phases.size()) / kFeatureKeys;
  if (frame < 0 || frame >= n || static_cast<int>(bone_joints.size()) != joints ||
      static_cast<int>(style.size()) != styles ||
      static_cast<int>(sequence.sensors.size()) != sensors) {
    return false;
  }
  if (channels > 0 &&
      (phases == nullptr || phases->num_channels() != channels || phases->num_frames() != n)) {
    return false;
  }
  const double fps = sequence.fps();
  out->root = sequence.roots.roots[frame];
  out->root_velocity = sequence.roots.velocities[frame];
  bone_states_at_frame(sequence, bone_joints, frame, out->bones);
  out->trajectory.keys = trajectory_window(sequence.roots, frame);
  for (int k = 0; k < kFeatureKeys; ++k) {
    for (int s = 0; s < styles; ++s) out->trajectory.styles[k * styles + s] = style[s];
  }
  for (int k = 0; k < kContactKeys; ++k) {
    const int f = reflect_index(key_frame(frame, k, fps), n);
    for (int c = 0; c < sensors; ++c) out->contacts[k * sensors + c] = sequence.contacts[f][c];
  }
  for (int k = 0; k < kFeatureKeys && channels > 0; ++k) {
    const int f = key_frame(frame, k, fps);
    for (int c = 0; c < channels; ++c) out->phases[k * channels + c] = phase_sample(*phases, f, c);
  }
  return true;
}

}  // namespace mib
