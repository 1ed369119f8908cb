#include "mib/core/pose_interpolation.h"

#include <cmath>

namespace mib {

Quat reference_slerp(const Quat& a, const Quat& b, double t) {
  double dot = a.dot(b);
  Eigen::Vector4d end = b.coeffs();
  if (dot < 0.0) {
    dot = -dot;
    end = -end;
  }
  double w0 = 1.0 - t;
  double w1 = t;
  if (1.0 - dot >= 0.01) {
    const double omega = std::acos(dot);
    const double sin_omega = std::sin(omega);
    w0 = std::sin((1.0 - t) * omega) / sin_omega;
    w1 = std::sin(t * omega) / sin_omega;
  }
  Quat result;
  result.coeffs() = w0 * a.coeffs() + w1 * end;
  return result.normalized();
}

Pose interpolate_pose(const Pose& start, const Pose& end, double t) {
  Pose pose = start;
  for (size_t j = 0; j < start.rotations.size(); ++j) {
    pose.rotations[j] = reference_slerp(start.rotations[j], end.rotations[j], t);
    pose.translations[j] =
        start.translations[j] + t * (end.translations[j] - start.translations[j]);
  }
  return pose;
}

}  // namespace mib
