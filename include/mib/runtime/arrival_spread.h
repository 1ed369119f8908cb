// Spreading the arrival error over a segment, for output generated a segment at a time.
//
// The network in-betweening toward a key arrives a little off it (LaFAN1 validation: 15 cm and
// 22 degrees mean over the joints at 30 frames, RESULTS.md). The streaming controller blends its
// output into the key over the segment's last part (ControllerOptions::blend_in), so the whole
// difference is made up in a few frames. When a whole segment is generated before it is shown
// (generate_sequence, mib eval), the difference can grow in over the whole segment instead: step
// f of n is corrected by spread_weight(f / n) of it, so the correction starts from nothing (and no
// velocity) at the segment's start and ends on the key. The weight is smoothstep squared (a
// quarter at halfway): the network drifts off slowly at first (LaFAN1 validation, L2P at 5 / 15
// / 30 frames: 0.305 / 0.973 / 1.877 against 0.346 / 0.994 / 1.902 with smoothstep itself and
// 0.313 / 0.981 / 1.875 with its cube).
//
// The body is corrected joint by joint in its parent's frame (the root bone in the world: its
// position and rotation), so a limb's correction turns with the body as the body turns through
// the segment. The feet, when given, keep the places the output had them at (a planted foot
// does not slide with the body's correction; the legs are solved to reach them), but for a foot
// in the air following the body's correction across the floor (catching up with it within about
// kFreeFootCatchUpSeconds, so that it lands where the corrected body can reach it), until the
// last `foot_release` of the segment, but at least kMinFootCatchUpSeconds, over which they are
// blended into the key's as the streaming blend blends them (foot_blend_progress: a foot in the
// air catches up, a planted one waits until halfway). Their height and rotation are corrected
// over that last part alone. On LaFAN1's validation subject this was both more accurate and
// cleaner than letting the feet take up their share with the body all along (which slid
// planted feet: foot skate at 60 frames 1.53 cm/frame against 1.34) or sharing it out over each
// foot's frames in the air (which sank free feet toward a key whose feet stand lower): RESULTS.md
// section 0l. Where the correction is large (the authoring example's keys, reached 25-31 cm and
// 30 degrees off), a planted foot can still fall out of reach of its leg as the body moves on,
// and is dragged: not the default for that reason (KeysGenerationOptions).
#ifndef MIB_RUNTIME_ARRIVAL_SPREAD_H_
#define MIB_RUNTIME_ARRIVAL_SPREAD_H_

#include <span>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/core/skeleton.h"
#include "mib/runtime/foot_ik.h"
#include "mib/runtime/pose_assembly.h"

namespace mib {

// Over a short segment the feet still move into the key's over this long (or the whole segment):
// over the last tenth of 5 frames they would pop onto the key on its frame.
constexpr double kMinFootCatchUpSeconds = 0.3;
// The time constant with which a foot in the air follows the body's correction across the floor.
constexpr double kFreeFootCatchUpSeconds = 0.1;

struct ArrivalSpreadSetup {
  const Skeleton* skeleton = nullptr;
  const PoseAssembler* assembler = nullptr;
  int root_bone = 0;                 // joints above it are left as they are
  const FootLocker* feet = nullptr;  // null: the feet are corrected with the body
  double foot_release = 0.1;         // part of the segment over which the feet move on
  double frame_rate = 30.0;          // frames per second, for kMinFootCatchUpSeconds
};

// The part of the arrival error corrected at `x` in [0, 1] of the segment: smoothstep(x)^2.
double spread_weight(double x);

// Corrects `frames`, the segment's steps after its start (the last one on the key's frame), from
// `arrival` (the pose the network reached on the key's frame) toward `key`. `contacts` holds each
// frame's held contacts (one per contact sensor; empty vectors: none held). The last frame is
// left as it is (it is the key). Allocates.
void spread_arrival_error(const ArrivalSpreadSetup& setup, const GlobalPose& arrival,
                          const GlobalPose& key, std::span<const std::vector<float>> contacts,
                          std::span<GlobalPose> frames);

}  // namespace mib

#endif  // MIB_RUNTIME_ARRIVAL_SPREAD_H_
