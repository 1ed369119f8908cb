// The character state the feature encoders read: the root, every posture bone's world position,
// forward, up and velocity, the 13-key root trajectory with per-key styles, contacts at the past
// keys and phase samples at all keys. Training fills it from a MotionSequence frame
// (character_state_at_frame); the runtime keeps one and updates it from the network's outputs, and
// both hand it to the same encoders (input_encoder.h, output_encoder.h).
//
// Everything is in world space, metres, seconds, in double like the rest of the motion core; the
// encoders convert to root frames and float. Buffers are sized once (resize); after that, filling
// a state and encoding it allocate nothing, so the runtime can do it every frame.
//
// Posture bones: the profile's root bone (the hips) and its descendants, in skeleton order
// (feature_bones). Joints above the root bone, such as the world-anchored "joint_Root" of the
// Bandai Namco rigs, carry no motion of the character: expressed in the root frame they would only
// repeat the root's world position, which no feature should depend on.
#ifndef MIB_CORE_CHARACTER_STATE_H_
#define MIB_CORE_CHARACTER_STATE_H_

#include <span>
#include <vector>

#include "mib/core/character_root.h"
#include "mib/core/feature_layout.h"
#include "mib/core/motion_sequence.h"
#include "mib/core/phase_series.h"
#include "mib/core/types.h"

namespace mib {

// One bone in world space. forward = R (0, 0, 1), up = R (0, 1, 0) of its world rotation.
struct BoneState {
  Vec3 position = Vec3::Zero();
  Vec3 forward = Vec3::UnitZ();
  Vec3 up = Vec3::UnitY();
  Vec3 velocity = Vec3::Zero();  // metres per second
};

// The 13-key window around a time, world space, with S style values per key ([key * S + s]).
struct TrajectoryState {
  Trajectory keys;
  std::vector<float> styles;
};

struct CharacterState {
  RootTransform root;
  Vec3 root_velocity = Vec3::Zero();
  std::vector<BoneState> bones;     // J, world space
  TrajectoryState trajectory;       // keys 0..12 around this state's time
  std::vector<float> contacts;      // keys 0..6 (6 = now): [key * C + sensor], in [0, 1]
  std::vector<PhaseSample> phases;  // keys 0..12: [key * P + channel]

  // Sizes every buffer for `dims` (allocates; call once).
  void resize(const FeatureDims& dims);
  // True when the buffers have the sizes `dims` asks for.
  bool fits(const FeatureDims& dims) const;
};

// The pose to reach: its root and its bones in world space.
struct TargetState {
  RootTransform root;
  std::vector<BoneState> bones;  // J

  void resize(int joints) { bones.resize(joints); }
};

// The skeleton joints that are posture bones: `root_joint` and its descendants, in index order.
std::vector<int> feature_bones(const Skeleton& skeleton, int root_joint);

// The frame nearest to key `key` of `frame` at `fps`: frame + round((key - 6) / 6 * fps). May lie
// outside the clip; callers apply the clip's reflection rules.
int key_frame(int frame, int key, double fps);

// Fills `out` (sized for `layout`) with the state of `sequence` at `frame`:
//   - root, root velocity and the trajectory window from the sequence's root series (reflected
//     outside the clip);
//   - bones `bone_joints` (feature_bones) with world position, forward, up and velocity, the
//     backward difference of the world position at the clip's rate (forward on frame 0);
//   - contacts at keys 0..6 and phase samples at keys 0..12 at the nearest frames (contacts
//     reflected in time, phases continued: phase_series.h);
//   - the same `style` (S values) at every key.
// `phases` may be null when the layout has no phase channels. False if sizes do not match the
// layout (the phase series must have P channels and the sequence's frame count) or `frame` lies
// outside the clip. Allocates nothing.
bool character_state_at_frame(const MotionSequence& sequence, std::span<const int> bone_joints,
                              const PhaseSeries* phases, std::span<const float> style, int frame,
                              CharacterState* out);

// Bones only (position, forward, up, velocity) of `frame`; `out` has one entry per bone joint.
void bone_states_at_frame(const MotionSequence& sequence, std::span<const int> bone_joints,
                          int frame, std::span<BoneState> out);

// The target at `frame`: that frame's root and bones.
bool target_state_at_frame(const MotionSequence& sequence, std::span<const int> bone_joints,
                           int frame, TargetState* out);

}  // namespace mib

#endif  // MIB_CORE_CHARACTER_STATE_H_
