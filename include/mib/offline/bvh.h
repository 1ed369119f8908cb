// BVH (Biovision Hierarchy) reading and writing.
//
// The reader accepts what real files contain: any number and order of channels per joint, End Site
// blocks, CRLF or LF line ends, tabs and repeated spaces, scientific notation. Rotations are read
// in degrees and composed in channel order (see rotation.h); the channel layout is kept on the
// skeleton so that writing reproduces it. Malformed input throws ParseError naming file, line,
// column and what was expected; the reader never returns a partial clip. Details of what is
// accepted:
//   - keywords and channel names in any letter case; "Frames:" and "Frame Time:" with the colon
//     attached or not; a UTF-8 byte-order mark; a leading '+' on numbers; values too small for a
//     double read as zero;
//   - a ROOT/JOINT name is the rest of its line up to a brace, trimmed (inner spaces are kept);
//   - OFFSET is required in every joint, CHANNELS is optional (no line = no channels);
//   - each frame's values are on one line of their own: a line with too few or too many values is
//     an error, as is a blank line between frames; blank lines at the end of the file are fine;
//   - a joint's position channels replace the matching components of its local translation (the
//     others keep the offset); rotation channels compose in order, R = R_c0 * R_c1 * ...
// Frame numbers in messages count from 1, like lines and columns.
//
// The writer emits the skeleton's channel layout (a default layout for joints that have none: six
// channels "Xposition Yposition Zposition Zrotation Yrotation Xrotation" on the root, the three
// rotations on other joints), with enough digits that read -> write -> read reproduces global joint
// positions to well under 1e-4 units. Where a layout cannot carry the motion it is widened: a joint
// whose rotation channels are not exactly three distinct axes is written with its position channels
// and "Zrotation Yrotation Xrotation"; a joint whose translation leaves its offset on an axis that
// has no position channel gets all three position channels. Joints are written depth-first
// (children in index order), which is the clip's own order for clips read from BVH. Positions,
// offsets and the frame time are written in the shortest form that reads back exactly; Euler angles
// (recomputed from the quaternions) with 12 significant digits. Line ends are "\n".
#ifndef MIB_OFFLINE_BVH_H_
#define MIB_OFFLINE_BVH_H_

#include <string>
#include <string_view>

#include "mib/core/clip.h"

namespace mib {

struct BvhReadOptions {
  // Upper bounds that reject absurd headers before allocating for them.
  int max_joints = 4096;
  long long max_frames = 50'000'000;
  // Bounds both frames x channels (values in the file) and frames x joints (transforms stored).
  long long max_values = 2'000'000'000;
};

// Parses BVH text. `source_name` is used in error messages (usually the file path).
Clip parse_bvh(std::string_view text, const std::string& source_name,
               const BvhReadOptions& options = {});

// Reads and parses a BVH file; throws Error if it cannot be opened.
Clip read_bvh(const std::string& path, const BvhReadOptions& options = {});

// Formats a clip as BVH text. Throws Error for a clip that cannot be written: an invalid skeleton,
// a non-positive frame time, a frame without one finite rotation and translation per joint, or a
// joint name that BVH cannot hold (empty, braces, line breaks, leading/trailing whitespace).
std::string format_bvh(const Clip& clip);

// Writes a clip to `path` atomically: the text goes to a temporary file beside it, which is then
// renamed over the target, so an existing file is never left half-written. Throws Error on failure.
void write_bvh(const Clip& clip, const std::string& path);

}  // namespace mib

#endif  // MIB_OFFLINE_BVH_H_
