#include "mib/core/character_root.h"

#include <cmath>

#include "mib/core/rotation.h"

namespace mib {
namespace {

Vec3 horizontal(const Vec3& v) { return Vec3(v.x(), 0.0, v.z()); }

// Yaw rotation taking +Z to the horizontal direction `forward` (assumed non-zero).
Quat yaw_towards(const Vec3& forward) {
  return quat_from_yaw(std::atan2(forward.x(), forward.z()));
}

// Signed yaw angle from direction a to direction b about +Y, radians in (-pi, pi].
double signed_yaw(const Vec3& a, const Vec3& b) {
  return std::atan2(a.z() * b.x() - a.x() * b.z(), a.x() * b.x() + a.z() * b.z());
}

int find_bone(const Skeleton& skeleton, const std::string& name, const char* field,
              std::string* error) {
  const int index = skeleton.find(name);
  if (index < 0 && error->empty()) {
    *error = std::string("profile field \"") + field + "\" names bone \"" + name +
             "\", which the skeleton does not have";
  }
  return index;
}

// The raw root at `index`, reflected in time outside the clip.
RootTransform reflected_root(const std::vector<RootTransform>& roots, int index) {
  const int n = static_cast<int>(roots.size());
  if (index >= 0 && index < n) return roots[index];
  RootTransform result = roots[reflect_index(index, n)];
  const Vec3& boundary = roots[index < 0 ? 0 : n - 1].position;
  result.position = 2.0 * boundary - result.position;
  return result;
}

}  // namespace

bool resolve_root_bones(const SkeletonProfile& profile, const Skeleton& skeleton, RootBones* out,
                        std::string* error) {
  error->clear();
  RootBones bones;
  bones.facing = profile.facing;
  bones.hips = find_bone(skeleton, profile.root_bone, "root_bone", error);
  if (profile.facing == FacingMethod::kHipsAndShoulders) {
    bones.left_hip = find_bone(skeleton, profile.left_hip, "facing.left_hip", error);
    bones.right_hip = find_bone(skeleton, profile.right_hip, "facing.right_hip", error);
    bones.left_shoulder = find_bone(skeleton, profile.left_shoulder, "facing.left_shoulder", error);
    bones.right_shoulder =
        find_bone(skeleton, profile.right_shoulder, "facing.right_shoulder", error);
  } else {
    bones.neck = find_bone(skeleton, profile.neck, "facing.neck", error);
  }
  if (!error->empty()) return false;
  *out = bones;
  return true;
}

RootTransform raw_root(const GlobalPose& pose, const RootBones& bones,
                       const Vec3& fallback_forward) {
  RootTransform root;
  root.position = horizontal(pose.positions[bones.hips]);
  Vec3 forward;
  if (bones.facing == FacingMethod::kHipsAndShoulders) {
    // Right-handed, Y up: a character whose left is +X faces +Z, so forward = left x up.
    const Vec3 hips = horizontal(pose.positions[bones.left_hip] - pose.positions[bones.right_hip]);
    const Vec3 shoulders =
        horizontal(pose.positions[bones.left_shoulder] - pose.positions[bones.right_shoulder]);
    Vec3 left = Vec3::Zero();
    if (hips.squaredNorm() > 1e-20) left += hips.normalized();
    if (shoulders.squaredNorm() > 1e-20) left += shoulders.normalized();
    forward = left.cross(Vec3::UnitY());
  } else {
    forward = horizontal(pose.positions[bones.neck] - pose.positions[bones.hips]);
  }
  if (!(forward.squaredNorm() > 1e-20)) forward = horizontal(fallback_forward);
  if (!(forward.squaredNorm() > 1e-20)) forward = Vec3::UnitZ();
  root.rotation = yaw_towards(forward);
  return root;
}

int reflect_index(int index, int n) {
  if (n <= 1) return 0;
  const int period = 2 * (n - 1);
  int i = index % period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

RootTransform RootSeries::root_at_time(double time) const {
  const double x = time * fps;
  const double base = std::floor(x);
  const double alpha = x - base;
  const int i0 = static_cast<int>(base);
  const RootTransform a = reflected_root(roots, i0);
  if (alpha < 1e-12) return a;
  const RootTransform b = reflected_root(roots, i0 + 1);
  RootTransform result;
  result.position = (1.0 - alpha) * a.position + alpha * b.position;
  result.rotation = a.rotation.slerp(alpha, b.rotation).normalized();
  return result;
}

Vec3 RootSeries::velocity_at_time(double time) const {
  // Point reflection of positions keeps velocities: the mirrored time has the same velocity.
  const int n = size();
  const double x = time * fps;
  const double base = std::floor(x);
  const double alpha = x - base;
  const int i0 = static_cast<int>(base);
  const Vec3& a = velocities[reflect_index(i0, n)];
  const Vec3& b = velocities[reflect_index(i0 + 1, n)];
  return (1.0 - alpha) * a + alpha * b;
}

RootSeries compute_root_series(const std::vector<GlobalPose>& poses, const RootBones& bones,
                               double fps, const RootSmoothingOptions& options) {
  RootSeries series;
  series.fps = fps;
  const int n = static_cast<int>(poses.size());
  std::vector<RootTransform> raw(n);
  Vec3 previous_forward = Vec3::UnitZ();
  for (int i = 0; i < n; ++i) {
    raw[i] = raw_root(poses[i], bones, previous_forward);
    previous_forward = raw[i].forward();
  }
  series.roots = raw;
  if (options.enabled && n > 1) {
    const int half = std::max(1, static_cast<int>(std::lround(options.window_s * fps)));
    const int count = 2 * half + 1;
    std::vector<double> gaussian(count);
    std::vector<Vec3> forwards(count);
    for (int k = 0; k < count; ++k) {
      const double u = (k - half) / (0.5 * half);
      gaussian[k] = std::exp(-u * u);
    }
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < count; ++k) forwards[k] = reflected_root(raw, i - half + k).forward();
      // The turning rate (degrees per second) sets how sharp the averaging kernel is: a plain
      // average when walking straight, a narrow one in fast turns so they are not smeared.
      double rate_sum = 0.0;
      double rate_weight = 0.0;
      for (int k = 0; k + 1 < count; ++k) {
        const double w = 0.5 * (gaussian[k] + gaussian[k + 1]);
        rate_sum += w * radians_to_degrees(signed_yaw(forwards[k], forwards[k + 1])) * fps;
        rate_weight += w;
      }
      const double power = degrees_to_radians(std::abs(rate_sum / rate_weight));
      Vec3 average = Vec3::Zero();
      for (int k = 0; k < count; ++k) average += std::pow(gaussian[k], power) * forwards[k];
      average = horizontal(average);
      if (average.squaredNorm() > 1e-12) series.roots[i].rotation = yaw_towards(average);
    }
  }
  series.velocities.resize(n);
  for (int i = 0; i < n; ++i) {
    const Vec3 previous = reflected_root(series.roots, i - 1).position;
    series.velocities[i] = (series.roots[i].position - previous) * fps;
  }
  return series;
}

Trajectory trajectory_window(const RootSeries& series, int frame) {
  Trajectory trajectory;
  const double pivot_time = frame / series.fps;
  for (int k = 0; k < kTrajectoryKeys; ++k) {
    const double time = pivot_time + trajectory_key_time(k);
    const RootTransform root = series.root_at_time(time);
    trajectory[k].position = root.position;
    trajectory[k].direction = root.forward();
    trajectory[k].velocity = series.velocity_at_time(time);
  }
  return trajectory;
}

Trajectory trajectory_to_local(const Trajectory& world, const RootTransform& root) {
  Trajectory local;
  for (int k = 0; k < kTrajectoryKeys; ++k) {
    local[k].position = root.point_to_local(world[k].position);
    local[k].direction = root.direction_to_local(world[k].direction);
    local[k].velocity = root.direction_to_local(world[k].velocity);
  }
  return local;
}

}  // namespace mib
