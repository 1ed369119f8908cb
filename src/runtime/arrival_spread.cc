#include "mib/runtime/arrival_spread.h"

#include <algorithm>
#include <cmath>

#include "mib/core/easing.h"

namespace mib {
namespace {

Quat fraction_of(const Quat& rotation, double weight) {
  return Quat::Identity().slerp(weight, rotation).normalized();
}

}  // namespace

double spread_weight(double x) {
  const double s = smoothstep(x);
  return s * s;
}

void spread_arrival_error(const ArrivalSpreadSetup& setup, const GlobalPose& arrival,
                          const GlobalPose& key, std::span<const std::vector<float>> contacts,
                          std::span<GlobalPose> frames) {
  const Skeleton& skeleton = *setup.skeleton;
  const int joints = skeleton.num_joints();
  const size_t root = static_cast<size_t>(setup.root_bone);
  // The body below the root bone (parents come before children).
  std::vector<char> in_body(static_cast<size_t>(joints), 0);
  in_body[root] = 1;
  for (int j = setup.root_bone + 1; j < joints; ++j) {
    const int parent = skeleton.joint(j).parent;
    in_body[static_cast<size_t>(j)] = parent >= 0 && in_body[static_cast<size_t>(parent)];
  }
  // The full correction: of the root bone in the world, of every other joint in its parent's
  // frame (arrival local * correction = key local).
  std::vector<Quat> correction(static_cast<size_t>(joints), Quat::Identity());
  correction[root] = (key.rotations[root] * arrival.rotations[root].conjugate()).normalized();
  for (int j = setup.root_bone + 1; j < joints; ++j) {
    const size_t i = static_cast<size_t>(j);
    if (!in_body[i]) continue;
    const size_t p = static_cast<size_t>(skeleton.joint(j).parent);
    const Quat arrival_local = arrival.rotations[p].conjugate() * arrival.rotations[i];
    const Quat key_local = key.rotations[p].conjugate() * key.rotations[i];
    correction[i] = (arrival_local.conjugate() * key_local).normalized();
  }
  const Vec3 root_shift = key.positions[root] - arrival.positions[root];

  const int n = static_cast<int>(frames.size());
  const int feet = setup.feet ? setup.feet->num_feet() : 0;
  std::vector<double> foot_progress(static_cast<size_t>(feet), 0.0);
  std::vector<double> foot_across(static_cast<size_t>(feet), 0.0);
  const double catch_up = 1.0 - std::exp(-1.0 / (kFreeFootCatchUpSeconds * setup.frame_rate));
  const double foot_window = std::min<double>(
      n, std::max(setup.foot_release * n, kMinFootCatchUpSeconds * setup.frame_rate));
  GlobalPose uncorrected;
  for (int f = 0; f + 1 < n; ++f) {
    GlobalPose& pose = frames[static_cast<size_t>(f)];
    uncorrected = pose;
    const double weight = spread_weight((f + 1.0) / n);
    pose.rotations[root] =
        (fraction_of(correction[root], weight) * uncorrected.rotations[root]).normalized();
    for (int j = setup.root_bone + 1; j < joints; ++j) {
      const size_t i = static_cast<size_t>(j);
      if (!in_body[i]) continue;
      const size_t p = static_cast<size_t>(skeleton.joint(j).parent);
      const Quat local = uncorrected.rotations[p].conjugate() * uncorrected.rotations[i];
      pose.rotations[i] =
          (pose.rotations[p] * local * fraction_of(correction[i], weight)).normalized();
    }
    pose.positions[root] = uncorrected.positions[root] + weight * root_shift;
    setup.assembler->update_descendants(setup.root_bone, &pose);

    const double left = n - (f + 1.0);
    const double t = left < foot_window ? 1.0 - left / foot_window : 0.0;
    const std::vector<float>& held = contacts[static_cast<size_t>(f)];
    for (int foot = 0; foot < feet; ++foot) {
      const size_t sensor = static_cast<size_t>(setup.feet->foot_sensor(foot));
      const double contact =
          std::clamp(sensor < held.size() ? static_cast<double>(held[sensor]) : 0.0, 0.0, 1.0);
      double& progress = foot_progress[static_cast<size_t>(foot)];
      if (t > 0.0) progress = foot_blend_progress(progress, contact, t);
      double& across = foot_across[static_cast<size_t>(foot)];
      across += catch_up * (1.0 - contact) * (weight - across);
      across = std::max(across, progress);
      setup.feet->shift_foot(foot, uncorrected, arrival, key, progress, across, &pose);
    }
  }
}

}  // namespace mib
