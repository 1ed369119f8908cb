// The encoding of one in-betweening window for the learned residual interpolation
// (runtime/delta_model.h, trained by train/delta_trainer.h): what the network reads, and how its
// output becomes poses. One implementation for training and run time.
//
// A window is the last `context_frames` poses before a gap, the key after it and the gap's length
// n. Everything is expressed in the *ground frame* of the last context pose: its root's position
// on the floor and its root's rotation about the vertical (+Y), so the network sees the same
// numbers wherever and whichever way the character stands. A pose encodes as
//   [root position in the ground frame / length_unit (3),
//    6-D rotation (the first two columns of the matrix) of the root in the ground frame and of
//    every other joint's local rotation (6 per joint)],
// pose_size() numbers. The network's input is the context poses and the key, encoded, then (with
// global_positions) the global positions of every joint of those poses in the ground frame
// (divided by length_unit, 3 per joint, by forward kinematics through the parents and each pose's
// own joint translations), then two numbers for n. Its output is a correction to the benchmark's
// interpolation (core/ pose_interpolation.h) at `control_points` evenly spaced times strictly
// inside the gap, zero at both ends; a gap frame's correction is the piecewise-linear blend of
// those at its time k / (n + 1). Decoding adds it to the interpolated pose's encoding and
// orthonormalises each 6-D pair (Gram-Schmidt); joint translations other than the root's stay
// interpolated.
#ifndef MIB_CORE_DELTA_WINDOW_H_
#define MIB_CORE_DELTA_WINDOW_H_

#include <span>
#include <string>
#include <vector>

#include "mib/core/pose.h"
#include "mib/core/types.h"

namespace mib {

// The window settings a residual interpolation model is trained for (stored in its file).
struct DeltaWindowShape {
  int num_joints = 0;
  int context_frames = 10;  // poses before the gap the network reads (the benchmark gives 10)
  int control_points = 20;  // corrections per gap, at times (j + 1) / (control_points + 1)
  int min_length = 5;       // gap lengths (frames) it was trained on
  int max_length = 45;
  double length_unit = 1.0;  // positions are divided by this (the data's mean root height)
  // The input also holds the joints' global positions (what L2P measures; a network of dense
  // layers would otherwise have to learn forward kinematics).
  bool global_positions = false;

  int pose_size() const { return 3 + 6 * num_joints; }
  int positions_size() const { return global_positions ? 3 * num_joints : 0; }
  int input_size() const { return (context_frames + 1) * (pose_size() + positions_size()) + 2; }
  int output_size() const { return control_points * pose_size(); }
  // Empty when every field is in range, else what is not.
  std::string validate() const;
};

// Where a window is seen from: `yaw` turns ground-frame directions into the world's.
struct GroundFrame {
  Quat yaw = Quat::Identity();
  Vec3 origin = Vec3::Zero();
};

// The root's position on the floor (y = 0) and the root rotation's twist about +Y (for which a
// turn of the whole character about +Y turns the frame by exactly that).
GroundFrame ground_frame_of(const Pose& pose);

// Writes shape.pose_size() numbers.
void encode_pose(const Pose& pose, const GroundFrame& frame, double length_unit, double* out);

// The network's input (shape.input_size() numbers, not normalised) for the last
// shape.context_frames poses of `context` (which must hold at least that many), the key and the
// gap length; the frame is the ground frame of context.back(). `parents` (each joint's, -1 for
// the root, parents before children) is read only with shape.global_positions.
void encode_window(const DeltaWindowShape& shape, std::span<const int> parents,
                   std::span<const Pose> context, const Pose& target, int length, double* out);

// The weight of each control point (shape.control_points numbers) at gap frame k (1..length).
void control_point_weights(int control_points, int length, int k, double* weights);

// The gap's poses (frames 1..length) from the network's correction (shape.output_size() numbers,
// control point after control point).
std::vector<Pose> decode_window(const DeltaWindowShape& shape, const Pose& last_context,
                                const Pose& target, int length, const float* correction);

}  // namespace mib

#endif  // MIB_CORE_DELTA_WINDOW_H_
