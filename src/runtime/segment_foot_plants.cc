#include "mib/runtime/segment_foot_plants.h"

#include <algorithm>
#include <vector>

#include "mib/core/easing.h"

namespace mib {
namespace {

Vec3 horizontal(const Vec3& v) { return Vec3(v.x(), 0.0, v.z()); }

// Where the toe tip of the run of frames a..b of `tips` (index 0: the start frame, the last: the
// end frame) is held: on a kept frame where the run reaches one (on both: moving evenly from the
// one to the other), else at the run's mean place.
Vec3 plant_place(std::span<const Vec3> tips, int a, int b, int k) {
  const int last = static_cast<int>(tips.size()) - 1;
  const Vec3 first = horizontal(tips[0]);
  const Vec3 end = horizontal(tips[static_cast<size_t>(last)]);
  if (a == 0 && b == last) return first + (end - first) * (static_cast<double>(k) / last);
  if (a == 0) return first;
  if (b == last) return end;
  Vec3 mean = Vec3::Zero();
  for (int i = a; i <= b; ++i) mean += horizontal(tips[static_cast<size_t>(i)]);
  return mean / (b - a + 1);
}

// The horizontal shift of each frame that plants one foot whose toe tip is at `tips`; `planted`
// marks the frames on the floor and the two kept ones (shift 0), the others are in the air.
void plant_runs(std::span<const Vec3> tips, std::span<const char> held,
                const SegmentFootPlantsSetup& setup, double limit, std::vector<Vec3>* shift,
                std::vector<char>* planted) {
  const int last = static_cast<int>(tips.size()) - 1;
  const double top = setup.floor + setup.plant_height;
  auto on_floor = [&](int k) {
    return tips[static_cast<size_t>(k)].y() < top || held[static_cast<size_t>(k)];
  };
  for (int a = 0; a <= last;) {
    if (!on_floor(a)) {
      ++a;
      continue;
    }
    int b = a;
    while (b < last && on_floor(b + 1)) ++b;
    for (int k = a; k <= b; ++k) {
      Vec3 d = plant_place(tips, a, b, k) - horizontal(tips[static_cast<size_t>(k)]);
      // A foot the body has left further behind is dragged along at the limit.
      const double distance = d.norm();
      if (distance > limit) d *= limit / distance;
      (*shift)[static_cast<size_t>(k)] = d;
      (*planted)[static_cast<size_t>(k)] = 1;
    }
    a = b + 1;
  }
  for (const int kept : {0, last}) {
    (*shift)[static_cast<size_t>(kept)] = Vec3::Zero();
    (*planted)[static_cast<size_t>(kept)] = 1;
  }
}

}  // namespace

void plant_feet_over_segment(const SegmentFootPlantsSetup& setup, const GlobalPose& start,
                             std::span<const std::vector<float>> contacts,
                             std::span<GlobalPose> frames) {
  const FootLocker& feet = *setup.feet;
  const int n = static_cast<int>(frames.size());
  if (n < 2) return;
  std::vector<Vec3> tips(static_cast<size_t>(n + 1));
  std::vector<Vec3> shift(tips.size());
  std::vector<char> planted(tips.size());
  std::vector<char> held(tips.size());
  for (int foot = 0; foot < feet.num_feet(); ++foot) {
    const size_t sensor = static_cast<size_t>(feet.foot_sensor(foot));
    for (int k = 1; k <= n; ++k) {
      const std::vector<float>& c = contacts[static_cast<size_t>(k - 1)];
      held[static_cast<size_t>(k)] = sensor < c.size() && c[sensor] >= setup.contact;
    }
    tips[0] = feet.toe_tip_position(start, foot);
    for (int k = 1; k <= n; ++k) {
      tips[static_cast<size_t>(k)] =
          feet.toe_tip_position(frames[static_cast<size_t>(k - 1)], foot);
    }
    std::fill(shift.begin(), shift.end(), Vec3::Zero());
    std::fill(planted.begin(), planted.end(), 0);
    plant_runs(tips, held, setup, setup.max_shift * feet.leg_length(foot), &shift, &planted);
    // In the air, from the shift of the frame on the floor before to that of the one after.
    for (int k = 1; k < n;) {
      if (planted[static_cast<size_t>(k)]) {
        ++k;
        continue;
      }
      const int before = k - 1;
      int after = k;
      while (!planted[static_cast<size_t>(after)]) ++after;
      for (int g = k; g < after; ++g) {
        const double w = smoothstep(static_cast<double>(g - before) / (after - before));
        shift[static_cast<size_t>(g)] =
            (1.0 - w) * shift[static_cast<size_t>(before)] + w * shift[static_cast<size_t>(after)];
      }
      k = after;
    }
    for (int k = 1; k < n; ++k) {
      const Vec3& s = shift[static_cast<size_t>(k)];
      if (s.squaredNorm() < 1e-12) continue;
      GlobalPose& pose = frames[static_cast<size_t>(k - 1)];
      feet.move_sensor(foot, feet.sensor_position(pose, foot) + s, &pose);
    }
  }
}

}  // namespace mib
