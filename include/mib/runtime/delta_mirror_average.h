// Test-time mirror averaging for the residual interpolation (runtime/delta_model.h).
//
// Each gap is in-betweened twice: as given, and mirrored left to right (core/mirror.h: the world
// reflected across a vertical plane, each left joint swapped with its right partner). The second
// answer is mirrored back and the two are averaged, frame by frame (root translations halfway,
// local rotations by the benchmark's slerp halfway). A model trained on clips and their mirror
// images (mib train-delta --mirror) makes different errors on the two, so their average is closer
// to the truth: on LaFAN1 subject 4, L2P at 30 frames 1.069 against 1.112 for the one pass
// (RESULTS.md section 0o). It costs twice the network and two mirrors of each window, and like
// the one pass it reaches the key exactly (the correction is zero there).
#ifndef MIB_RUNTIME_DELTA_MIRROR_AVERAGE_H_
#define MIB_RUNTIME_DELTA_MIRROR_AVERAGE_H_

#include <span>
#include <vector>

#include "mib/core/mirror.h"
#include "mib/core/pose.h"
#include "mib/core/skeleton.h"
#include "mib/runtime/delta_model.h"

namespace mib {

class DeltaMirrorAverage {
 public:
  // `skeleton` must be the model's (delta_skeleton_mismatch) and `map` an involution of its
  // joints (map[map[j]] == j); throws std::invalid_argument otherwise. `network` must outlive
  // this.
  DeltaMirrorAverage(const DeltaInterpolator& network, Skeleton skeleton, MirrorMap map);

  // The averaged gap poses of each request (frames 1..length); throws std::invalid_argument with
  // DeltaInterpolator::check()'s message for a request it cannot serve.
  std::vector<std::vector<Pose>> in_between(std::span<const DeltaRequest> requests) const;

 private:
  const DeltaInterpolator& network_;
  Skeleton skeleton_;
  MirrorMap map_;
};

}  // namespace mib

#endif  // MIB_RUNTIME_DELTA_MIRROR_AVERAGE_H_
