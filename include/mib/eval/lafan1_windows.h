// Evaluation windows as the LaFAN1 benchmark cuts and canonicalises them.
//
// A clip of T frames is cut into windows [i, i + length) for i = 0, offset, 2 * offset, ... while
// i + length < T (strictly: the reference loop never takes a window that ends on the last frame).
// Each window is then canonicalised, in this order:
//   1. centring: the mean horizontal (X, Z) position of the root bone over all frames of the window
//      is subtracted, so the window sits around the vertical axis through the origin;
//   2. facing: the whole window is rotated about the vertical axis so that the root bone's facing
//      at the key frame (frame 9, the last context frame) points along +X. The facing is the root
//      bone's global rotation applied to a fixed local axis ((0, 1, 0) for LaFAN1's Hips), with its
//      Y component zeroed and normalised.
// Both are rigid motions of the world, so they are applied to joint 0's global transform only;
// every other joint's local transform is unchanged. Lengths are in the clip's units.
#ifndef MIB_EVAL_LAFAN1_WINDOWS_H_
#define MIB_EVAL_LAFAN1_WINDOWS_H_

#include <vector>

#include "mib/core/clip.h"
#include "mib/core/profile.h"
#include "mib/core/types.h"

namespace mib::eval {

struct WindowScheme {
  int length = 65;
  int offset = 40;
};

// The LaFAN1 schemes: training statistics and the standard test set.
inline constexpr WindowScheme kLafan1TrainWindows{50, 20};
inline constexpr WindowScheme kLafan1TestWindows{65, 40};
inline constexpr int kContextFrames = 10;  // frames 0..9 are the past context

// Start frames of the windows of a clip with `num_frames` frames.
std::vector<int> window_starts(int num_frames, const WindowScheme& scheme);

struct Canonicalisation {
  int root_joint = 0;                // the bone whose position is centred and whose facing is used
  Vec3 facing_axis = Vec3::UnitY();  // in the root bone's frame
  int key_frame = kContextFrames - 1;
};

// A window: `frames` are copies of the clip's poses, canonicalised once cut.
struct MotionWindow {
  int clip_index = -1;  // which clip of the set it came from
  int start = 0;        // first frame in that clip
  std::vector<Pose> frames;
};

// The horizontal facing of a global rotation: q * axis with Y zeroed, normalised; +X if that is
// degenerate (the axis points straight up or down).
Vec3 horizontal_facing(const Quat& global_rotation, const Vec3& axis);

// The global rotation of `joint` in `pose` (the product of local rotations down from the root).
Quat global_rotation_of(const Skeleton& skeleton, const Pose& pose, int joint);

// Centres and rotates the window in place (steps 1 and 2 above). The window must have more than
// `canon.key_frame` frames.
void canonicalise_window(const Skeleton& skeleton, const Canonicalisation& canon,
                         MotionWindow* window);

// Cuts the windows of `clip` (its index in the set: `clip_index`) and canonicalises each; only the
// first `keep_frames` frames of each are kept (all if <= 0): the LaFAN1 reference canonicalises the
// 65-frame window and then scores a prefix of it.
std::vector<MotionWindow> cut_windows(const Clip& clip, int clip_index, const WindowScheme& scheme,
                                      const Canonicalisation& canon, int keep_frames = 0);

// The facing axis for a skeleton without LaFAN1's convention: the profile's facing direction
// (hips and shoulders, or neck - hips) expressed in the root bone's frame, averaged over `frames`
// and snapped to the nearest coordinate axis when within 30 degrees of it (rigs usually have a
// bone axis that points forward; LaFAN1's Hips give (0, 1, 0)). Throws mib::Error if the profile's
// bones are missing or the direction cannot be found.
Vec3 derive_facing_axis(const Skeleton& skeleton, const SkeletonProfile& profile,
                        const std::vector<const Pose*>& frames);

}  // namespace mib::eval

#endif  // MIB_EVAL_LAFAN1_WINDOWS_H_
