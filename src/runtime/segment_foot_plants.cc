#include "mib/runtime/segment_foot_plants.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "mib/core/easing.h"

namespace mib {
namespace {

Vec3 horizontal(const Vec3& v) { return Vec3(v.x(), 0.0, v.z()); }

// Frames first..last of one foot (index 0: the segment's start frame; the last index: its end
// frame).
struct FrameRange {
  int first = 0;
  int last = 0;
  int size() const { return last - first + 1; }
};

// One foot over the segment: its toe tip on every frame, and which frames it is on the floor.
struct FootTrack {
  std::vector<Vec3> tips;
  std::vector<char> on_floor;
  std::vector<FrameRange> steps;  // the shuffle steps added (in the air from then on)
};

// The runs of consecutive frames on which the foot is on the floor: its plants.
std::vector<FrameRange> floor_runs(const FootTrack& track) {
  std::vector<FrameRange> runs;
  const int last = static_cast<int>(track.tips.size()) - 1;
  for (int a = 0; a <= last; ++a) {
    if (!track.on_floor[static_cast<size_t>(a)]) continue;
    int b = a;
    while (b < last && track.on_floor[static_cast<size_t>(b + 1)]) ++b;
    runs.push_back({a, b});
    a = b;
  }
  return runs;
}

// Where the toe tip of `run` is held: on a kept frame where the run reaches one (on both: moving
// evenly from the one to the other), else at the run's mean place; place(k) for k in the run.
struct PlantPlace {
  Vec3 first_place = Vec3::Zero();
  Vec3 last_place = Vec3::Zero();
  FrameRange run;
  Vec3 place(int k) const {
    if (run.size() == 1) return first_place;
    return first_place +
           (last_place - first_place) * (static_cast<double>(k - run.first) / (run.size() - 1));
  }
};

PlantPlace plant_place(std::span<const Vec3> tips, const FrameRange& run) {
  const int last = static_cast<int>(tips.size()) - 1;
  PlantPlace plant;
  plant.run = run;
  const Vec3 start = horizontal(tips[0]);
  const Vec3 end = horizontal(tips[static_cast<size_t>(last)]);
  if (run.first == 0 && run.last == last) {
    plant.first_place = start;
    plant.last_place = end;
  } else if (run.first == 0) {
    plant.first_place = plant.last_place = start;
  } else if (run.last == last) {
    plant.first_place = plant.last_place = end;
  } else {
    Vec3 mean = Vec3::Zero();
    for (int k = run.first; k <= run.last; ++k) mean += horizontal(tips[static_cast<size_t>(k)]);
    plant.first_place = plant.last_place = mean / run.size();
  }
  return plant;
}

// How many of `frames` another foot is off the floor on (in the air, or on a step of its own).
int frames_others_are_up(std::span<const FootTrack> tracks, size_t self, const FrameRange& frames) {
  int up = 0;
  for (int k = frames.first; k <= frames.last; ++k) {
    for (size_t t = 0; t < tracks.size(); ++t) {
      if (t != self && !tracks[t].on_floor[static_cast<size_t>(k)]) {
        ++up;
        break;
      }
    }
  }
  return up;
}

// Whether holding the foot at one place over `run` would slide or drag it, so that it should step
// instead. A run that reaches the segment's start or end frame holds the foot where that frame
// has it: where the network has slid the foot along the floor from there (from the start's place
// to the end's, or away from one of them) by more than `step_distance`, holding it so slides it
// just as far. Any other run is held at its mean place, which slides nothing unless the body
// leaves the foot further behind than `limit` and drags it.
bool needs_step(std::span<const Vec3> tips, const FrameRange& run,
                const SegmentFootPlantsSetup& setup, double limit) {
  const int last = static_cast<int>(tips.size()) - 1;
  const Vec3 from = horizontal(tips[static_cast<size_t>(run.first)]);
  const Vec3 to = horizontal(tips[static_cast<size_t>(run.last)]);
  if ((to - from).norm() <= setup.step_distance) return false;
  if (run.first == 0 || run.last == last) return true;
  const PlantPlace plant = plant_place(tips, run);
  for (int k = run.first; k <= run.last; ++k) {
    if ((plant.place(k) - horizontal(tips[static_cast<size_t>(k)])).norm() > limit) return true;
  }
  return false;
}

// The `length` frames of `run` to step on: centred where the network's foot passes halfway from
// the run's first place to its last, or as near there as the run allows while the other feet
// stand (at most a third of the step with another foot up); at least one frame of the run is
// left on the floor at either end.
std::optional<FrameRange> place_step(std::span<const FootTrack> tracks, size_t self,
                                     const FrameRange& run, int length) {
  if (run.size() < length + 2) return std::nullopt;
  const std::vector<Vec3>& tips = tracks[self].tips;
  const Vec3 from = horizontal(tips[static_cast<size_t>(run.first)]);
  const Vec3 to = horizontal(tips[static_cast<size_t>(run.last)]);
  int halfway = run.last;
  for (int k = run.first; k <= run.last; ++k) {
    const Vec3 at = horizontal(tips[static_cast<size_t>(k)]);
    if ((at - to).squaredNorm() <= (at - from).squaredNorm()) {
      halfway = k;
      break;
    }
  }
  const int lowest = run.first + 1;
  const int highest = run.last - length;
  const int wanted = std::clamp(halfway - length / 2, lowest, highest);
  std::optional<FrameRange> best;
  int best_up = 0;
  for (int first = lowest; first <= highest; ++first) {
    const FrameRange step{first, first + length - 1};
    const int up = frames_others_are_up(tracks, self, step);
    if (!best || up < best_up ||
        (up == best_up && std::abs(first - wanted) < std::abs(best->first - wanted))) {
      best = step;
      best_up = up;
    }
  }
  if (!best || 3 * best_up > length) return std::nullopt;
  return best;
}

// The `step_seconds` step that replaces the slide or drag of `run` (needs_step), where the run
// and the other feet leave room for it. (Shorter steps where there is no room for that, down to
// 0.2 s, cut LaFAN1's foot skate a little more but stepped the authoring example's feet early,
// while the network held them in contact: 10.8 cm/s on its contact frames against 1.5, its
// resting toe tips 11.8 cm/s against 1.6; RESULTS.md section 0n.)
std::optional<FrameRange> shuffle_step(std::span<const FootTrack> tracks, size_t self,
                                       const FrameRange& run, const SegmentFootPlantsSetup& setup,
                                       double limit) {
  if (!needs_step(tracks[self].tips, run, setup, limit)) return std::nullopt;
  const int length =
      std::max(2, static_cast<int>(std::lround(setup.step_seconds * setup.frame_rate)));
  return place_step(tracks, self, run, length);
}

// The horizontal shift of each frame that holds one foot's plants; `planted` marks the frames on
// the floor and the two kept ones (shift 0), the others (in the air) blend between their
// neighbours' shifts.
void plant_foot(const FootTrack& track, double limit, std::vector<Vec3>* shift,
                std::vector<char>* planted) {
  const int last = static_cast<int>(track.tips.size()) - 1;
  for (const FrameRange& run : floor_runs(track)) {
    const PlantPlace plant = plant_place(track.tips, run);
    for (int k = run.first; k <= run.last; ++k) {
      Vec3 d = plant.place(k) - horizontal(track.tips[static_cast<size_t>(k)]);
      // A foot the body has left further behind is dragged along at the limit.
      const double distance = d.norm();
      if (distance > limit) d *= limit / distance;
      (*shift)[static_cast<size_t>(k)] = d;
      (*planted)[static_cast<size_t>(k)] = 1;
    }
  }
  for (const int kept : {0, last}) {
    (*shift)[static_cast<size_t>(kept)] = Vec3::Zero();
    (*planted)[static_cast<size_t>(kept)] = 1;
  }
  // In the air, from the shift of the frame on the floor before to that of the one after.
  for (int k = 1; k < last;) {
    if ((*planted)[static_cast<size_t>(k)]) {
      ++k;
      continue;
    }
    const int before = k - 1;
    int after = k;
    while (!(*planted)[static_cast<size_t>(after)]) ++after;
    for (int g = k; g < after; ++g) {
      const double w = smoothstep(static_cast<double>(g - before) / (after - before));
      (*shift)[static_cast<size_t>(g)] = (1.0 - w) * (*shift)[static_cast<size_t>(before)] +
                                         w * (*shift)[static_cast<size_t>(after)];
    }
    k = after;
  }
}

}  // namespace

void plant_feet_over_segment(const SegmentFootPlantsSetup& setup, const GlobalPose& start,
                             std::span<const std::vector<float>> contacts,
                             std::span<GlobalPose> frames) {
  const FootLocker& feet = *setup.feet;
  const int n = static_cast<int>(frames.size());
  if (n < 2) return;
  const double top = setup.floor + setup.plant_height;
  std::vector<FootTrack> tracks(static_cast<size_t>(feet.num_feet()));
  for (int foot = 0; foot < feet.num_feet(); ++foot) {
    FootTrack& track = tracks[static_cast<size_t>(foot)];
    const size_t sensor = static_cast<size_t>(feet.foot_sensor(foot));
    track.tips.resize(static_cast<size_t>(n + 1));
    track.on_floor.resize(track.tips.size());
    track.tips[0] = feet.toe_tip_position(start, foot);
    for (int k = 1; k <= n; ++k) {
      track.tips[static_cast<size_t>(k)] =
          feet.toe_tip_position(frames[static_cast<size_t>(k - 1)], foot);
    }
    for (int k = 0; k <= n; ++k) {
      const std::vector<float>* c = k > 0 ? &contacts[static_cast<size_t>(k - 1)] : nullptr;
      const bool held = c && sensor < c->size() && (*c)[sensor] >= setup.contact;
      track.on_floor[static_cast<size_t>(k)] = track.tips[static_cast<size_t>(k)].y() < top || held;
    }
  }
  // Slides and drags become steps, one foot after another, each stepping while the others stand.
  for (size_t self = 0; self < tracks.size(); ++self) {
    const double limit = setup.max_shift * feet.leg_length(static_cast<int>(self));
    for (const FrameRange& run : floor_runs(tracks[self])) {
      const std::optional<FrameRange> step = shuffle_step(tracks, self, run, setup, limit);
      if (!step) continue;
      for (int k = step->first; k <= step->last; ++k)
        tracks[self].on_floor[static_cast<size_t>(k)] = 0;
      tracks[self].steps.push_back(*step);
    }
  }
  std::vector<Vec3> shift(static_cast<size_t>(n + 1));
  std::vector<char> planted(shift.size());
  std::vector<double> lift(shift.size());
  for (int foot = 0; foot < feet.num_feet(); ++foot) {
    const FootTrack& track = tracks[static_cast<size_t>(foot)];
    std::fill(shift.begin(), shift.end(), Vec3::Zero());
    std::fill(planted.begin(), planted.end(), 0);
    std::fill(lift.begin(), lift.end(), 0.0);
    plant_foot(track, setup.max_shift * feet.leg_length(foot), &shift, &planted);
    for (const FrameRange& step : track.steps) {
      const double across = (horizontal(track.tips[static_cast<size_t>(step.last + 1)]) +
                             shift[static_cast<size_t>(step.last + 1)] -
                             horizontal(track.tips[static_cast<size_t>(step.first - 1)]) -
                             shift[static_cast<size_t>(step.first - 1)])
                                .norm();
      const double height =
          std::clamp(setup.step_lift * across, setup.step_height[0], setup.step_height[1]);
      for (int k = step.first; k <= step.last; ++k) {
        const double t = static_cast<double>(k - step.first + 1) / (step.size() + 1);
        lift[static_cast<size_t>(k)] = height * std::sin(std::numbers::pi * t);
      }
    }
    for (int k = 1; k < n; ++k) {
      const Vec3 s = shift[static_cast<size_t>(k)] + Vec3(0.0, lift[static_cast<size_t>(k)], 0.0);
      if (s.squaredNorm() < 1e-12) continue;
      GlobalPose& pose = frames[static_cast<size_t>(k - 1)];
      feet.move_sensor(foot, feet.sensor_position(pose, foot) + s, &pose);
    }
  }
}

}  // namespace mib
