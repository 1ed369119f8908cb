#include "mib/eval/results.h"

#include <limits>

namespace mib::eval {

const std::vector<MetricInfo>& metric_infos() {
  static const std::vector<MetricInfo> infos = {
      {"l2q", "L2Q", "", "", 3},
      {"l2p", "L2P", "", "", 3},
      {"npss", "NPSS", "", "", 4},
      {"foot_skate", "Foot skate", "cm/frame", "foot_skate_ground_truth", 3},
      {"foot_penetration", "Foot below the floor", "cm", "foot_penetration_ground_truth", 2},
      {"joint_updates", "Angular joint updates", "deg/s", "joint_updates_ground_truth", 1},
      {"reach_cm", "Target reach before correction (position)", "cm", "", 2},
      {"reach_deg", "Target reach before correction (rotation)", "deg", "", 2},
  };
  return infos;
}

const MetricInfo* find_metric(const std::string& key) {
  for (const MetricInfo& info : metric_infos()) {
    if (info.key == key) return &info;
  }
  return nullptr;
}

double LengthScores::value(const std::string& key) const {
  const auto found = metrics.find(key);
  if (found == metrics.end()) return std::numeric_limits<double>::quiet_NaN();
  return found->second.mean();
}

}  // namespace mib::eval
