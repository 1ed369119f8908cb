// The per-window metrics of an in-betweening evaluation, as running means that can be merged
// across windows, motion classes and threads.
//
//   L2Q   per frame: the L2 norm of the difference of all joints' global quaternions (4 numbers
//         each, no sign alignment: the reference applies none); averaged over frames.
//   L2P   per frame: the L2 norm of the difference of all joints' global positions after
//         z-scoring each (joint, axis) with training statistics; averaged over frames.
//   foot skate (paper 5.1): over consecutive frame pairs, the horizontal movement of each foot on
//         the pairs where it is low (height above its floor level under 1.5 cm at the later
//         frame) and slow vertically (under 1 m/s); averaged over those (pair, foot) events, in
//         centimetres per frame.
//   foot penetration: over the frames and feet, how far the foot is below its floor level (0 at or
//         above it), in centimetres: feet sinking into the ground.
//   joint updates (vividness): the mean angle between consecutive local rotations of all joints,
//         in degrees per second.
//   target reach: mean over joints of the position (cm) and global rotation (degrees) error of
//         a pose against the target keyframe; the protocol scores the pose a method arrived at on
//         the keyframe's frame before any final correction (the paper's measure).
// The protocols score foot skate and joint updates on the n steps from the last context frame
// through the transition, not the step into the given target: a method that freezes (zero
// velocity) then scores 0 rather than its pop at the keyframe, which target reach measures.
// NPSS is in npss.h. Units: lengths are in the clip's units times `unit_scale` metres.
#ifndef MIB_EVAL_METRICS_H_
#define MIB_EVAL_METRICS_H_

#include <span>
#include <vector>

#include "mib/core/pose.h"
#include "mib/core/profile.h"
#include "mib/core/skeleton.h"
#include "mib/eval/global_motion.h"
#include "mib/eval/position_stats.h"

namespace mib::eval {

// A weighted running mean; mean() is NaN while empty.
struct MeanAccumulator {
  double sum = 0.0;
  double weight = 0.0;

  void add(double value, double w = 1.0) {
    sum += value * w;
    weight += w;
  }
  void merge(const MeanAccumulator& other) {
    sum += other.sum;
    weight += other.weight;
  }
  double mean() const;
};

// Adds one value per frame. Both motions must have the same frames and joints.
void accumulate_l2q(const GlobalMotion& truth, const GlobalMotion& predicted, MeanAccumulator* out);
void accumulate_l2p(const GlobalMotion& truth, const GlobalMotion& predicted,
                    const PositionStats& stats, MeanAccumulator* out);

// A point that touches the ground: a joint, or its end site (a toe tip, a paw).
struct FootPoint {
  int joint = -1;
  Vec3 local_offset = Vec3::Zero();  // the end site's offset, or zero for the joint itself
  double ground_height = 0.0;        // clip units: the Y at which this point stands on the floor
};

struct FootSkateOptions {
  std::vector<FootPoint> feet;
  double unit_scale = 0.01;               // metres per clip unit
  double frame_time = 1.0 / 30.0;         // seconds
  double height_threshold_m = 0.015;      // a foot below this height above the floor can skate
  double vertical_speed_threshold = 1.0;  // metres per second
};

// The feet among a profile's contact bones: for a quadruped (neck-hips facing) all contacts; for
// a biped the contacts that hang below the left or right hip (so hands and the hips are not).
// Each is measured at the tip of its chain: down through single children to the leaf joint, at
// its end site where it has one (LaFAN1 LeftFoot -> LeftToe, a dog's paw -> the paw's end site).
std::vector<FootPoint> foot_points(const SkeletonProfile& profile, const Skeleton& skeleton);

// Scores every consecutive frame pair of `motion`. Adds one value per (pair, foot) event.
void accumulate_foot_skate(const GlobalMotion& motion, const FootSkateOptions& options,
                           MeanAccumulator* out);

// Adds one value per (frame, foot), frames 1 on (the frames whose arrival foot skate scores).
void accumulate_foot_penetration(const GlobalMotion& motion, const FootSkateOptions& options,
                                 MeanAccumulator* out);

// Adds one value per (frame pair, joint): the angle between consecutive local rotations, in
// degrees per second (`frame_time` seconds apart).
void accumulate_joint_updates(std::span<const Pose> poses, double frame_time, MeanAccumulator* out);

// Adds one value per joint: the position error in centimetres and the rotation error in degrees of
// frame `frame` of `motion` against frame `target_frame` of `target`.
void accumulate_target_reach(const GlobalMotion& motion, int frame, const GlobalMotion& target,
                             int target_frame, double unit_scale, MeanAccumulator* position_cm,
                             MeanAccumulator* rotation_deg);

}  // namespace mib::eval

#endif  // MIB_EVAL_METRICS_H_
