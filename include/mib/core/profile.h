// A skeleton profile: what mib needs to know about a family of skeletons beyond the file itself.
//
// It names the bones that define the character's root and facing, the bones whose ground contacts
// are detected (with thresholds), the left/right mirror pairs, the length unit and the frame rate
// that training and runtime use. Profiles are written as small JSON files (profile_io.h) and can be
// derived automatically from a skeleton (profile_derive.h); every field can be overridden.
#ifndef MIB_CORE_PROFILE_H_
#define MIB_CORE_PROFILE_H_

#include <string>
#include <utility>
#include <vector>

namespace mib {

enum class FacingMethod {
  kHipsAndShoulders,  // bipeds: average of (left - right) hip and shoulder vectors
  kNeckHips,          // quadrupeds: horizontal projection of neck - hips
};

struct ContactBone {
  std::string bone;                 // joint name
  bool end_site = false;            // measure at the joint's end site (e.g. a paw tip)
  double height_threshold = 0.15;   // metres: in contact at or below this height
  double velocity_threshold = 1.0;  // metres per second: never in contact above this speed
};

struct SkeletonProfile {
  std::string name;       // e.g. "lafan1"
  std::string root_bone;  // the hips (pelvis) joint, projected to the ground as the root
  FacingMethod facing = FacingMethod::kHipsAndShoulders;
  std::string left_hip, right_hip;            // kHipsAndShoulders
  std::string left_shoulder, right_shoulder;  // kHipsAndShoulders
  std::string neck;                           // kNeckHips (with root_bone as the hips)
  std::vector<ContactBone> contacts;
  std::vector<std::pair<std::string, std::string>> mirror_pairs;  // (left, right) joint names
  int mirror_axis = 0;       // world axis normal to the mirror plane: 0 = X, 1 = Y, 2 = Z
  double unit_scale = 0.01;  // multiply file lengths by this to get metres (0.01 for cm)
  double frame_rate = 30.0;  // frames per second used for training and runtime
};

}  // namespace mib

#endif  // MIB_CORE_PROFILE_H_
