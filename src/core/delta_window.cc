#include "mib/core/delta_window.h"

#include <algorithm>
#include <cmath>

#include "mib/core/kinematics.h"
#include "mib/core/pose_interpolation.h"
#include "mib/core/rotation.h"

namespace mib {
namespace {

void write_6d(const Quat& rotation, double* out) {
  const Mat3 m = rotation.toRotationMatrix();
  for (int r = 0; r < 3; ++r) {
    out[r] = m(r, 0);
    out[3 + r] = m(r, 1);
  }
}

// Gram-Schmidt on the 6-D pair; a degenerate pair (which a sane network never gives) falls back
// to `fallback`.
Quat read_6d(const double* in, const Quat& fallback) {
  Vec3 a(in[0], in[1], in[2]);
  Vec3 b(in[3], in[4], in[5]);
  const double a_norm = a.norm();
  if (!(a_norm > 1e-9)) return fallback;
  a /= a_norm;
  b -= a.dot(b) * a;
  const double b_norm = b.norm();
  if (!(b_norm > 1e-9)) return fallback;
  b /= b_norm;
  Mat3 m;
  m.col(0) = a;
  m.col(1) = b;
  m.col(2) = a.cross(b);
  return quat_align_hemisphere(Quat(m).normalized(), fallback);
}

// The global position of every joint in `frame`, divided by `length_unit` (3 per joint).
void encode_global_positions(const Pose& pose, std::span<const int> parents,
                             const GroundFrame& frame, double length_unit, double* out) {
  GlobalPose global;
  forward_kinematics(parents, pose, &global);
  const Quat to_ground = frame.yaw.conjugate();
  for (size_t j = 0; j < global.positions.size(); ++j) {
    const Vec3 position = to_ground * (global.positions[j] - frame.origin) / length_unit;
    for (int a = 0; a < 3; ++a) out[3 * j + static_cast<size_t>(a)] = position[a];
  }
}

}  // namespace

std::string DeltaWindowShape::validate() const {
  if (num_joints < 1 || num_joints > 1024) return "joint count out of range";
  if (context_frames < 1 || context_frames > 120) return "context frames out of range";
  if (control_points < 1 || control_points > 240) return "control points out of range";
  if (min_length < 1 || max_length < min_length || max_length > 1000)
    return "gap lengths out of range";
  if (!(length_unit > 0.0) || !std::isfinite(length_unit)) return "length unit not positive";
  return {};
}

GroundFrame ground_frame_of(const Pose& pose) {
  GroundFrame frame;
  const Quat& root = pose.rotations[0];
  const double norm = std::hypot(root.w(), root.y());
  if (norm > 1e-9) frame.yaw = Quat(root.w() / norm, 0.0, root.y() / norm, 0.0);
  frame.origin = pose.translations[0];
  frame.origin.y() = 0.0;
  return frame;
}

void encode_pose(const Pose& pose, const GroundFrame& frame, double length_unit, double* out) {
  const Quat to_ground = frame.yaw.conjugate();
  const Vec3 root = to_ground * (pose.translations[0] - frame.origin) / length_unit;
  out[0] = root.x();
  out[1] = root.y();
  out[2] = root.z();
  write_6d(to_ground * pose.rotations[0], out + 3);
  for (int j = 1; j < pose.num_joints(); ++j) write_6d(pose.rotations[j], out + 3 + 6 * j);
}

void encode_window(const DeltaWindowShape& shape, std::span<const int> parents,
                   std::span<const Pose> context, const Pose& target, int length, double* out) {
  const GroundFrame frame = ground_frame_of(context.back());
  const int size = shape.pose_size();
  const int slots = shape.context_frames + 1;
  const size_t first = context.size() - static_cast<size_t>(shape.context_frames);
  auto pose_of = [&](int f) -> const Pose& {
    return f < shape.context_frames ? context[first + static_cast<size_t>(f)] : target;
  };
  for (int f = 0; f < slots; ++f) encode_pose(pose_of(f), frame, shape.length_unit, out + f * size);
  double* positions = out + slots * size;
  if (shape.global_positions) {
    for (int f = 0; f < slots; ++f) {
      encode_global_positions(pose_of(f), parents, frame, shape.length_unit,
                              positions + f * shape.positions_size());
    }
  }
  double* tail = positions + slots * shape.positions_size();
  tail[0] = static_cast<double>(length) / shape.max_length;
  tail[1] = static_cast<double>(shape.min_length) / length;
}

void control_point_weights(int control_points, int length, int k, double* weights) {
  std::fill(weights, weights + control_points, 0.0);
  // Control point j sits at (j + 1) / (K + 1); the ends (0 and K + 1) carry no correction.
  const double position = static_cast<double>(k) / (length + 1) * (control_points + 1);
  const int below = static_cast<int>(std::floor(position));
  const double above_weight = position - below;
  if (below >= 1 && below <= control_points) weights[below - 1] = 1.0 - above_weight;
  if (below + 1 >= 1 && below + 1 <= control_points) weights[below] = above_weight;
}

std::vector<Pose> decode_window(const DeltaWindowShape& shape, const Pose& last_context,
                                const Pose& target, int length, const float* correction) {
  const GroundFrame frame = ground_frame_of(last_context);
  const int size = shape.pose_size();
  std::vector<double> weights(static_cast<size_t>(shape.control_points));
  std::vector<double> features(static_cast<size_t>(size));
  std::vector<Pose> poses;
  poses.reserve(static_cast<size_t>(length));
  for (int k = 1; k <= length; ++k) {
    Pose pose = interpolate_pose(last_context, target, static_cast<double>(k) / (length + 1));
    encode_pose(pose, frame, shape.length_unit, features.data());
    control_point_weights(shape.control_points, length, k, weights.data());
    for (int c = 0; c < shape.control_points; ++c) {
      if (weights[static_cast<size_t>(c)] == 0.0) continue;
      const float* point = correction + static_cast<ptrdiff_t>(c) * size;
      for (int i = 0; i < size; ++i)
        features[static_cast<size_t>(i)] += weights[static_cast<size_t>(c)] * point[i];
    }
    const Vec3 root(features[0], features[1], features[2]);
    pose.translations[0] = frame.yaw * (root * shape.length_unit) + frame.origin;
    const Quat interpolated_root = pose.rotations[0];
    const Quat ground_root =
        read_6d(features.data() + 3, frame.yaw.conjugate() * interpolated_root);
    pose.rotations[0] =
        quat_align_hemisphere((frame.yaw * ground_root).normalized(), interpolated_root);
    for (int j = 1; j < pose.num_joints(); ++j) {
      pose.rotations[j] = read_6d(features.data() + 3 + 6 * j, pose.rotations[j]);
    }
    poses.push_back(std::move(pose));
  }
  return poses;
}

}  // namespace mib
