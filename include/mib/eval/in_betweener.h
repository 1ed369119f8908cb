// The in-betweener interface: what an evaluation asks of a method, baseline or trained model.
//
// Given the past context frames of a window (frames 0..9, already canonicalised), the target
// keyframe (frame 10 + n) and the transition length n, a method returns the n poses of frames
// 10..9+n, and the pose it arrives at on frame 10 + n itself before any final correction onto the
// key (target reach measures how far that is from the key, as the paper does). Requests come in
// batches so that a network can run many windows in one pass; the requests of a batch share the
// skeleton and frame time but may ask for different lengths.
//
// Returned poses are full local poses (a rotation and a translation per joint, the clip's units).
// L2Q compares global quaternions without sign alignment, so a method should keep its
// quaternions continuous from the context and into the key (quaternion_signs.h; the models do;
// interpolation is the reference's, as it is).
#ifndef MIB_EVAL_IN_BETWEENER_H_
#define MIB_EVAL_IN_BETWEENER_H_

#include <span>
#include <string>
#include <vector>

#include "mib/core/pose.h"
#include "mib/core/profile.h"
#include "mib/core/skeleton.h"

namespace mib::eval {

struct InBetweenRequest {
  std::span<const Pose> context;  // oldest first; context.back() is the last frame before the gap
  const Pose* target = nullptr;   // the keyframe after the gap
  int length = 0;                 // n: how many poses to return
  // The n ground-truth poses of the gap. Only for the trajectory-control ablation, where a model
  // is given the true root path as a user's path (ModelInBetweener, ground_truth_path); every
  // other method and mode must not read it.
  std::span<const Pose> truth;
};

// What a method answers to one request.
struct InBetweenAnswer {
  std::vector<Pose> poses;  // frames 10..9+n
  // Frame 10 + n as the method reached it, before it was corrected onto the key: a model's own
  // prediction; the key itself for interpolation (built from it); the held pose for zero velocity.
  Pose arrival;
};

// Views into the evaluator's windows; valid only during the call that receives it.
struct InBetweenBatch {
  const Skeleton* skeleton = nullptr;
  const SkeletonProfile* profile = nullptr;  // null where the protocol has none (standard LaFAN1)
  double frame_time = 1.0 / 30.0;
  std::vector<InBetweenRequest> requests;
};

class InBetweener {
 public:
  virtual ~InBetweener() = default;

  // Short, stable key used in JSON and on the command line ("interp").
  virtual std::string name() const = 0;
  // Human-readable name for reports ("interpolation").
  virtual std::string display_name() const = 0;

  // Resizes `out` to the batch size and fills (*out)[i] with requests[i].length poses and the
  // arrival pose. Throws mib::Error when a request cannot be served (e.g. a skeleton the model was
  // not trained for).
  virtual void in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) = 0;
};

}  // namespace mib::eval

#endif  // MIB_EVAL_IN_BETWEENER_H_
