// The network output Y (feature_layout.h): what the next frame looks like, seen from the current
// root, from the target root and from the target's joints.
//
//   - the next root in the current root frame (ego) and in the target root frame (goal):
//     pos.xz, dir.xz, vel.xz; then the next root's styles (key 6 of the next trajectory);
//   - the next frame's future keys 7..12 in the next root frame, and in the target root frame
//     (with the key styles, see FeatureLayout::key_style_block);
//   - the next bones in the next root frame, and in target joint space (for bone j: origin at the
//     target bone j, rotation of the target root);
//   - the next frame's contacts (key 6 of its contacts);
//   - the phase update at the next frame's keys 6..12: per channel (a sin 2 pi p, a cos 2 pi p,
//     a, f).
// output_decoder.h inverts these blocks.
#ifndef MIB_CORE_OUTPUT_ENCODER_H_
#define MIB_CORE_OUTPUT_ENCODER_H_

#include <Eigen/Core>

#include "mib/core/character_state.h"
#include "mib/core/feature_layout.h"

namespace mib {

// Writes Y into `y` (output_size() floats). False, writing nothing, when a size does not match
// the layout. Allocates nothing.
bool encode_output(const FeatureLayout& layout, const RootTransform& current_root,
                   const CharacterState& next, const TargetState& target,
                   Eigen::Ref<Eigen::VectorXf> y);

}  // namespace mib

#endif  // MIB_CORE_OUTPUT_ENCODER_H_
