// The network input X (feature_layout.h) from a character state, a trajectory and a target.
//
// The single implementation: dataset building (training_sample.h) and the runtime call it with
// their own states, so training and inference features cannot drift apart.
//
//   - trajectory keys 0..12 in the target root frame: pos.xz, dir.xz, vel.xz, the time to the
//     target t_k = time_to_target - (k - 6) / 6 s, then the key's S styles;
//   - the current bones in the current root frame: pos, fwd, up, vel;
//   - the target pose's bones in the current root frame;
//   - contacts at keys 0..6, as stored;
//   - the phase manifold at keys 0..12: per channel a (sin 2 pi p, cos 2 pi p).
//
// Which trajectory is given is the caller's: like the reference exporter, training passes the
// next frame's window (the runtime shifts and controls its trajectory before encoding, which
// amounts to the same), while `time_to_target` counts from the current pose's time.
#ifndef MIB_CORE_INPUT_ENCODER_H_
#define MIB_CORE_INPUT_ENCODER_H_

#include <Eigen/Core>

#include "mib/core/character_state.h"
#include "mib/core/feature_layout.h"

namespace mib {

// Writes X into `x` (input_size() floats). False, writing nothing, when a size does not match
// the layout. Allocates nothing.
bool encode_input(const FeatureLayout& layout, const CharacterState& current,
                  const TrajectoryState& trajectory, const TargetState& target,
                  double time_to_target, Eigen::Ref<Eigen::VectorXf> x);

}  // namespace mib

#endif  // MIB_CORE_INPUT_ENCODER_H_
