#include "mib/core/contacts.h"

namespace mib {

bool resolve_contact_sensors(const SkeletonProfile& profile, const Skeleton& skeleton,
                             std::vector<ContactSensor>* out, std::string* error) {
  std::vector<ContactSensor> sensors;
  for (size_t i = 0; i < profile.contacts.size(); ++i) {
    const ContactBone& bone = profile.contacts[i];
    const std::string field = "contacts[" + std::to_string(i) + "]";
    ContactSensor sensor;
    sensor.joint = skeleton.find(bone.bone);
    if (sensor.joint < 0) {
      *error = "profile field \"" + field + ".bone\" names bone \"" + bone.bone +
               "\", which the skeleton does not have";
      return false;
    }
    if (bone.end_site && !skeleton.joint(sensor.joint).end_site) {
      *error = "profile field \"" + field + ".end_site\" asks for the end site of \"" + bone.bone +
               "\", which has none";
      return false;
    }
    sensor.end_site = bone.end_site;
    sensor.height_threshold = bone.height_threshold;
    sensor.velocity_threshold = bone.velocity_threshold;
    sensors.push_back(sensor);
  }
  *out = std::move(sensors);
  return true;
}

Vec3 contact_sensor_position(const Skeleton& skeleton, const GlobalPose& pose,
                             const ContactSensor& sensor) {
  return sensor.end_site ? end_site_position(skeleton, pose, sensor.joint)
                         : pose.positions[sensor.joint];
}

std::vector<std::vector<float>> detect_contacts(const Skeleton& skeleton,
                                                const std::vector<GlobalPose>& poses,
                                                const std::vector<ContactSensor>& sensors,
                                                double fps) {
  const int n = static_cast<int>(poses.size());
  std::vector<std::vector<float>> contacts(n, std::vector<float>(sensors.size(), 0.0f));
  for (size_t s = 0; s < sensors.size(); ++s) {
    for (int f = 0; f < n; ++f) {
      const Vec3 p = contact_sensor_position(skeleton, poses[f], sensors[s]);
      double speed = 0.0;
      if (n > 1) {
        const int a = f > 0 ? f - 1 : 0;
        const int b = f > 0 ? f : 1;
        speed = (contact_sensor_position(skeleton, poses[b], sensors[s]) -
                 contact_sensor_position(skeleton, poses[a], sensors[s]))
                    .norm() *
                fps;
      }
      const bool low = p.y() <= sensors[s].height_threshold;
      const bool slow = speed <= sensors[s].velocity_threshold;
      contacts[f][s] = (low && slow) ? 1.0f : 0.0f;
    }
  }
  return contacts;
}

}  // namespace mib
