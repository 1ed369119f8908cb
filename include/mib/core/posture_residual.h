// Residual posture: the network's posture output (Y's posture block: the next bones in the next
// root frame) as a change from its posture input (X's posture block: the current bones in the
// current root frame), for models trained with MoeConfig::posture_residual.
//
// One frame moves the root by a few centimetres and a degree or two, so the two blocks are nearly
// equal and their difference is small; a network that predicts the difference starts from "the
// pose stays" instead of from the mean pose, and its error scales with the motion of one frame
// rather than with the spread of all poses. Training subtracts X's block from Y's
// (to_posture_residual) and learns the difference's statistics; the runtime adds it back
// (from_posture_residual) before decoding. Both blocks hold J bones x (pos, fwd, up, vel).
#ifndef MIB_CORE_POSTURE_RESIDUAL_H_
#define MIB_CORE_POSTURE_RESIDUAL_H_

#include <span>

#include "mib/core/feature_layout.h"

namespace mib {

// y.posture -= x.posture. `x` and `y` are one sample of the layout's input and output sizes.
void to_posture_residual(const FeatureLayout& layout, std::span<const float> x, std::span<float> y);
// y.posture += x.posture: the inverse.
void from_posture_residual(const FeatureLayout& layout, std::span<const float> x,
                           std::span<float> y);

}  // namespace mib

#endif  // MIB_CORE_POSTURE_RESIDUAL_H_
