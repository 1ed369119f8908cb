#include "mib/core/clip.h"

#include <cmath>
#include <string>

namespace mib {

std::string Clip::validate() const {
  if (std::string error = skeleton.validate(); !error.empty()) return error;
  if (!std::isfinite(frame_time) || frame_time <= 0.0) {
    return "frame time must be positive and finite, got " + std::to_string(frame_time);
  }
  const int joints = skeleton.num_joints();
  for (int f = 0; f < num_frames(); ++f) {
    const Pose& pose = frames[f];
    const std::string where = "frame " + std::to_string(f);
    if (pose.num_joints() != joints || static_cast<int>(pose.translations.size()) != joints) {
      return where + ": expected " + std::to_string(joints) + " rotations and translations";
    }
    for (int j = 0; j < joints; ++j) {
      if (!pose.translations[j].allFinite()) return where + ": translation is not finite";
      const double norm = pose.rotations[j].norm();
      if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-6) {
        return where + ": rotation of joint " + std::to_string(j) + " is not a unit quaternion";
      }
    }
  }
  return {};
}

}  // namespace mib
