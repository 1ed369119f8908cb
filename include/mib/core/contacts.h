// Ground contacts of a profile's contact bones, per frame.
//
// A sensor (a joint, or its end site) is in contact on a frame when its height is at or below the
// sensor's height threshold and its speed is at or below the velocity threshold. Heights are
// measured above the plane y = 0 and speeds by a backward difference (forward on the first frame),
// so the poses must be in the profile's units: metres (scale the clip by the profile's unit_scale
// first).
#ifndef MIB_CORE_CONTACTS_H_
#define MIB_CORE_CONTACTS_H_

#include <string>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/core/profile.h"
#include "mib/core/skeleton.h"

namespace mib {

struct ContactSensor {
  int joint = -1;
  bool end_site = false;
  double height_threshold = 0.15;
  double velocity_threshold = 1.0;
};

// False (with *error naming the bone) if a contact bone is missing or lacks the end site it names.
bool resolve_contact_sensors(const SkeletonProfile& profile, const Skeleton& skeleton,
                             std::vector<ContactSensor>* out, std::string* error);

// World position of a sensor on one pose.
Vec3 contact_sensor_position(const Skeleton& skeleton, const GlobalPose& pose,
                             const ContactSensor& sensor);

// contacts[frame][sensor] in {0, 1}.
std::vector<std::vector<float>> detect_contacts(const Skeleton& skeleton,
                                                const std::vector<GlobalPose>& poses,
                                                const std::vector<ContactSensor>& sensors,
                                                double fps);

}  // namespace mib

#endif  // MIB_CORE_CONTACTS_H_
