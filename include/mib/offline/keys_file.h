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

// An end-effector target of a key (the paper's end-effector constraints): a joint of the model
// (a hand or a foot) by name, at a position in metres: world coordinates, or relative to the
// start's root (x and z as a relative placement's, y up from the ground) when the key's
// placement is relative.
struct EffectorSpec {
  std::string joint;
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

// A keyframe. Full: a clip frame, met entirely at `time_s`. Partial (joints given, or no clip):
// only the listed joints of the pose and the effectors are met; the model fills in the rest.
struct KeySpec {
  ClipFrameRef pose;    // `clip` empty: no pose (a partial key; `place` then says where it is)
  double time_s = 0.0;  // seconds after the start
  std::optional<Placement> place;
  // Style weights by name for the segment that ends at this key; empty keeps the style.
  std::vector<std::pair<std::string, double>> style;
  // When given, only these joints of `pose` are pinned (names of the model's skeleton; which
  // joints may be pinned is the model's: its root bone and end effectors).
  std::optional<std::vector<std::string>> joints;
  std::vector<EffectorSpec> effectors;
  int line = 0;  // where the key starts in the file (from 1), for messages; 0 when unknown

  bool has_pose() const { return !pose.clip.empty(); }
  bool partial() const { return !has_pose() || joints.has_value(); }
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
// increase from > 0, frames >= 0, weights >= 0, path times increasing, finite effector
// positions, keys without a pose placed, no joint both pinned and an effector. Throws mib::Error /
// ParseError naming the file and line (a key's errors: "FILE:LINE: keys[i]...": its first line).
KeysFile read_keys_file(const std::string& path);
KeysFile parse_keys_file(const std::string& text, const std::string& path);

// "file.bvh:120" or "file.bvh:120:mirror" (the command line's --from / --to). Throws mib::Error
// naming the option when malformed.
ClipFrameRef parse_clip_frame(const std::string& text, const std::string& option);

}  // namespace mib

#endif  // MIB_OFFLINE_KEYS_FILE_H_
