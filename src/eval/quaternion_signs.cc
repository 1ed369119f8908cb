#include "mib/eval/quaternion_signs.h"

#include <vector>

#include "mib/core/kinematics.h"

namespace mib::eval {

void choose_quaternion_signs(std::span<const int> parents, const Pose& before, std::span<Pose> gap,
                             const Pose& after) {
  const size_t joints = parents.size();
  const size_t n = gap.size();
  if (n == 0) return;
  std::vector<GlobalPose> globals(n);  // the gap's global rotations as given
  for (size_t k = 0; k < n; ++k) forward_kinematics(parents, gap[k], &globals[k]);
  GlobalPose start, end;
  forward_kinematics(parents, before, &start);
  forward_kinematics(parents, after, &end);
  // sign[k][j]: the sign wanted for joint j's global quaternion on gap frame k.
  std::vector<std::vector<double>> sign(n, std::vector<double>(joints, 1.0));
  for (size_t j = 0; j < joints; ++j) {
    Eigen::Vector4d previous = start.rotations[j].coeffs();
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector4d q = globals[k].rotations[j].coeffs();
      sign[k][j] = q.dot(previous) < 0.0 ? -1.0 : 1.0;
      previous = sign[k][j] * q;
    }
    if (previous.dot(end.rotations[j].coeffs()) >= 0.0)
      continue;  // continuous into the key as well
    // Each frame takes the sign nearer the end it is nearer in time: on the subject-4 benchmark
    // windows this came closer to the best sign per frame than a change at the middle.
    for (size_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k + 1) / static_cast<double>(n + 1);
      const Eigen::Vector4d q = globals[k].rotations[j].coeffs();
      const double lean =
          (1.0 - t) * q.dot(start.rotations[j].coeffs()) + t * q.dot(end.rotations[j].coeffs());
      sign[k][j] = lean < 0.0 ? -1.0 : 1.0;
    }
  }
  // A local flip of joint j flips the global quaternion of j and of everything below it, so
  // the local sign is the wanted global sign over the parent's.
  for (size_t k = 0; k < n; ++k) {
    for (size_t j = 0; j < joints; ++j) {
      const int parent = parents[j];
      const double local =
          parent < 0 ? sign[k][j] : sign[k][j] * sign[k][static_cast<size_t>(parent)];
      if (local < 0.0) gap[k].rotations[j].coeffs() = -gap[k].rotations[j].coeffs();
    }
  }
}

}  // namespace mib::eval
