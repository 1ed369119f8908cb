// Planting the feet over a segment, for output generated a segment at a time.
//
// The streaming foot locker (foot_ik.h) decides each frame from that frame alone: a foot is held
// from the predicted contact, and where the network lands a foot while still moving it, or lets
// it go before a key, the held foot slides (LaFAN1 validation: foot skate 3.5-3.8x the motion
// capture's, RESULTS.md section 0k). A caller that has the whole segment before showing it
// (generate_sequence, mib eval) knows each foot's time on the floor from start to end. Every run
// of frames on which a foot is on the floor (its toe tip within `plant_height` of the floor, or
// the foot held with at least `contact`, whose tip may be up in a heel strike or stand a little
// higher than the floor the plants are given) is a plant, and its toe tip is held at one place
// for the whole run: the run's mean place (so that the shift is shared between its ends), or
// where the tip is on the segment's start or end frame when the run reaches one, since those
// frames are shown as they are. Between plants, in the air, the shift that holding them took
// blends smoothly (smoothstep) from one plant's to the next's (and to nothing on the start and
// end frames), so a foot is moved while it swings and not while it rests. A foot the body has
// left more than `max_shift` of the leg length behind is dragged along at that distance. The
// legs are solved to the shifted places (as far as they reach); the feet keep their rotations
// and heights, the body is not moved.
//
// Where holding a run at one place would slide the foot over the floor (a run reaching the start
// or end frame, which fix its place, while the network moves the foot on by more than
// `step_distance`: LaFAN1's feet standing from the start to the key while the network shuffles
// them) or drag it (a run the body outruns), the foot steps instead: the run is split in two
// plants with a step of `step_seconds` between them (where the run has room for it), centred
// where the network's foot passes halfway, the foot lifted (a sine arc, `step_lift` of the
// distance it crosses) and carried by the same smoothstep as any swing. Feet step one at a time:
// a step is placed where the other feet stand (another foot up on at most a third of it), and
// where there is no such room the foot keeps sliding rather than leave the body with no support.
//
// Chosen on LaFAN1's validation subject (long protocol, RESULTS.md section 0m): foot skate at 30
// / 60 / 120 frames fell from 1.29 / 1.35 / 1.39 to 0.68 / 0.58 / 0.56 cm a frame (the ground
// truth's 0.36) for L2P +0.1 / +0.9 / +0.5 %. With the tip's height alone (no `contact`) 0.67 /
// 0.57 / 0.54 for L2P -0.2 / 0.0 / +0.1 %, but a foot held in contact whose tip stood 2-8 cm up
// then moved with the shift of the air (the authoring example's contact frames: 90th percentile
// 19.8 cm/s against 3.3). `max_shift` 0.35 / 0.5 / 0.7 (tip heights only) gave skate 0.75 / 0.67
// / 0.67, 0.67 / 0.57 / 0.54 and 0.61 / 0.50 / 0.44: 0.5, about as far as a planted foot stands
// from the hips in a walking stride. Leaving a run further off unplanted instead of dragging it
// (at 0.35) gave 0.98 / 1.03 / 1.13; a band of 4 cm instead of 2 (kToePlantHeight) 1.06 / 1.15 /
// 1.23 (a foot's swings low over the floor merge its steps into long runs). The steps (RESULTS.md
// section 0n) took foot skate to 0.43 / 0.41 / 0.34 (1.18x / 1.13x / 0.93x the ground truth's)
// for L2P 0.0 / -0.4 / -0.2 %; `step_distance` 3 or 8 cm changed it by under 3 %; shorter steps
// where a 0.3 s one has no room (down to 0.2 s) scored a little lower but stepped the authoring
// example's feet early, while the network held them in contact.
#ifndef MIB_RUNTIME_SEGMENT_FOOT_PLANTS_H_
#define MIB_RUNTIME_SEGMENT_FOOT_PLANTS_H_

#include <span>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/runtime/foot_ik.h"

namespace mib {

struct SegmentFootPlantsSetup {
  const FootLocker* feet = nullptr;
  double floor = 0.0;          // metres: the height toe tips rest at
  double plant_height = 0.02;  // metres above the floor
  double max_shift = 0.5;      // of the leg length
  double contact = 0.5;        // a foot held with at least this contact is on the floor
  // A run reaching the start or end frame over which the network slides the foot further than
  // this (metres) is split by a step (`step_seconds` long) that lifts the foot by `step_lift` of
  // the distance it crosses, within `step_height` (metres).
  double step_distance = 0.05;
  double step_seconds = 0.3;
  double step_lift = 0.3;
  double step_height[2] = {0.03, 0.08};
  double frame_rate = 30.0;  // frames per second
};

// Plants the feet of `frames`, the segment's steps after `start` (the pose shown on its first
// frame); the last frame is left as it is (the key, or the next segment's start). Allocates.
void plant_feet_over_segment(const SegmentFootPlantsSetup& setup, const GlobalPose& start,
                             std::span<const std::vector<float>> contacts,
                             std::span<GlobalPose> frames);

}  // namespace mib

#endif  // MIB_RUNTIME_SEGMENT_FOOT_PLANTS_H_
