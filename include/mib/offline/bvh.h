// BVH (Biovision Hierarchy) reading and writing.
//
// The reader accepts what real files contain: any number and order of channels per joint, End Site
// blocks, CRLF or LF line ends, tabs and repeated spaces, scientific notation. Rotations are read
// in degrees and composed in channel order (see rotation.h); the channel layout is kept on the
// skeleton so that writing reproduces it. Malformed input throws ParseError naming file, line,
// column and what was expected; the reader never returns a partial clip.
//
// The writer emits the skeleton's channel layout (a default layout for joints that have none: six
// channels "Xposition Yposition Zposition Zrotation Yrotation Xrotation" on the root, the three
// rotations on other joints), with enough digits that read -> write -> read reproduces global joint
// positions to well under 1e-4 units.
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
  long long max_values = 2'000'000'000;  // frames x channels
};

// Parses BVH text. `source_name` is used in error messages (usually the file path).
Clip parse_bvh(std::string_view text, const std::string& source_name,
               const BvhReadOptions& options = {});

// Reads and parses a BVH file; throws Error if it cannot be opened.
Clip read_bvh(const std::string& path, const BvhReadOptions& options = {});

// Formats a clip as BVH text.
std::string format_bvh(const Clip& clip);

// Writes a clip to `path` atomically: the text goes to a temporary file beside it, which is then
// renamed over the target, so an existing file is never left half-written. Throws Error on failure.
void write_bvh(const Clip& clip, const std::string& path);

}  // namespace mib

#endif  // MIB_OFFLINE_BVH_H_
