// Whole-clip operations: quaternion continuity, resampling to another frame rate, unit scaling.
//
// Each returns a new clip (or edits one in place where named so) and never changes the skeleton's
// topology.
#ifndef MIB_CORE_CLIP_OPS_H_
#define MIB_CORE_CLIP_OPS_H_

#include "mib/core/clip.h"

namespace mib {

// Flips each local quaternion to the hemisphere of the same joint's quaternion on the previous
// frame, so that consecutive rotations never jump between q and -q (needed for interpolation,
// networks and the LaFAN1 L2Q metric). The first frame is left as is.
void make_quaternions_continuous(Clip* clip);

// Resamples to `fps` frames per second: translations are interpolated linearly and rotations by
// slerp between the two nearest source frames. The output covers the same time span
// [0, (n-1) * frame_time] and has floor(span * fps + 0.01) + 1 frames (the slack absorbs frame
// times rounded in files); rotations past the span are clamped. fps must be positive.
Clip resample(const Clip& clip, double fps);

// The clip played backwards: the same frames in the opposite order (quaternions stay continuous,
// as their order along the clip is all that continuity depends on). Used to augment training
// data: a motion played backwards is a different, mostly plausible, motion.
Clip reverse_clip(const Clip& clip);

// Multiplies every offset, end site and translation by `factor` (e.g. 0.01 for centimetres to
// metres).
void scale_clip(Clip* clip, double factor);

// A guess of the clip's length unit from the character's height: the vertical (Y) extent of all
// joints and end sites on the first frame (the rest pose if there are no frames). Up to 5 units:
// "m"; up to 400: "cm"; up to 5000: "mm"; otherwise, or for an empty or flat skeleton: "unknown".
// Inches are not told apart from centimetres.
const char* guess_length_unit(const Clip& clip);

}  // namespace mib

#endif  // MIB_CORE_CLIP_OPS_H_
