// The keys file of `mib generate --keys`: a start state, keyframes with their times and styles,
// and an optional root path, as JSON (docs/keys_format.md has the format and an example).
//
// This reads and checks the file only; resolving clips, styles and placements against a model
// is the generator's. Clip paths are resolved relative to the keys file's folder.
#ifndef MIB_OFFLINE_KEYS_FILE_H_
#define MIB_OFFLINE_KEYS_FILE_H_

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mib {

// A pose taken from a clip frame: "clip" (a BVH file) and "frame" (0-based, in the file's frame
// rate), optionally mirrored.
struct ClipFrameRef {
  std::string clip;
  int frame = 0;
  bool mirror = false;
};

// Where to put a keyframe: its character root moved to a ground position (metres, x and z) and
// facing (degrees of yaw, 0 = +Z, 90 = +X), absolute or relative to the start's root.
struct Placement {
  double x = 0.0;
  double z = 0.0;
  double facing_deg = 0.0;
  bool relative = false;
};

struct KeySpec {
  ClipFrameRef pose;
  double time_s = 0.0;  // seconds after the start
  std::optional<Placement> place;
  // Style weights by name for the segment that ends at this key; empty keeps the style.
  std::vector<std::pair<std::string, double>> style;
  int line = 0;  // where the key starts in the file, for messages
};

struct PathPointSpec {
  double time_s = 0.0;
  double x = 0.0;
  double z = 0.0;
  std::optional<double> facing_deg;  // absent: the path's tangent
};

struct KeysFile {
  std::string path;  // the file read
  ClipFrameRef start;
  std::vector<KeySpec> keys;
  std::vector<PathPointSpec> path_points;
  bool path_relative = false;  // path positions and facings relative to the start's root
  std::optional<double> trajectory_control;  // tau in [0, 1]
};

// Reads and checks a keys file: JSON syntax (line and column), unknown keys, types, times that
// increase from > 0, frames >= 0, weights >= 0, path times increasing. Throws mib::Error /
// ParseError naming the file and line.
KeysFile read_keys_file(const std::string& path);
KeysFile parse_keys_file(const std::string& text, const std::string& path);

// "file.bvh:120" or "file.bvh:120:mirror" (the command line's --from / --to). Throws mib::Error
// naming the option when malformed.
ClipFrameRef parse_clip_frame(const std::string& text, const std::string& option);

}  // namespace mib

#endif  // MIB_OFFLINE_KEYS_FILE_H_
