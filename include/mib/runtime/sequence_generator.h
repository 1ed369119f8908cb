// In-betweening a whole sequence: context, then any number of keyframes with their frames and
// styles, optionally along a root path. Drives an InBetweeningController segment by segment and
// collects every frame.
#ifndef MIB_RUNTIME_SEQUENCE_GENERATOR_H_
#define MIB_RUNTIME_SEQUENCE_GENERATOR_H_

#include <span>
#include <string>
#include <vector>

#include "mib/runtime/controller.h"

namespace mib {

struct SequenceKey {
  KeyPose pose;
  int frame = 0;             // frames after the start frame (> the previous key's)
  std::vector<float> style;  // S weights for the segment leading here; empty keeps the style
};

struct GeneratedSequence {
  // Frame 0 is the start (the context frame), then one pose per step up to the last key.
  std::vector<GlobalPose> frames;
  std::vector<Vec3> roots;  // the character root position per frame
  // Per frame: the contacts the output holds (InBetweeningController::held_contacts).
  std::vector<std::vector<float>> contacts;
  std::vector<ReachError> reach;  // one per key, before the final correction
  int failed_key = -1;  // after a failure: the key (0-based) it is about, or -1 (the context)
};

// Runs `controller` from frame `start_frame` of `context` through `keys`; each segment's frames are
// corrected once its key is reached (InBetweeningController::finish_segment). False
// with *error (and out->failed_key) when the context or a key does not fit (frames must increase
// from 1).
bool generate_sequence(InBetweeningController* controller, const MotionSequence& context,
                       int start_frame, std::span<const SequenceKey> keys, GeneratedSequence* out,
                       std::string* error);

}  // namespace mib

#endif  // MIB_RUNTIME_SEQUENCE_GENERATOR_H_
