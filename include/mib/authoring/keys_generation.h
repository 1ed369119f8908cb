// A keys file (start, keyframes with times, placements and styles, an optional root path) turned
// into motion with a model: what `mib generate` writes and what the authoring tool plays.
#ifndef MIB_AUTHORING_KEYS_GENERATION_H_
#define MIB_AUTHORING_KEYS_GENERATION_H_

#include <optional>
#include <string>
#include <vector>

#include "mib/authoring/clip_frame_cache.h"
#include "mib/core/clip.h"
#include "mib/core/kinematics.h"
#include "mib/offline/keys_file.h"
#include "mib/runtime/controller.h"
#include "mib/runtime/model.h"

namespace mib {

struct KeysGenerationOptions {
  int context = 10;  // frames of the start clip put before the start frame (fewer if it has fewer)
  bool foot_ik = true;
  // Also plant toe tips near the floor, on the output alone (ControllerOptions::toe_plant_feedback
  // false): less sliding, the legs a little off the network's motion.
  bool plant_toes = false;
  bool bidirectional = true;
  // Spread each key's arrival error over its segment (ControllerOptions::spread_arrival_error)
  // instead of blending the output into the key over the segment's last tenth, as a streaming
  // runtime does: closer to the ground truth, but a planted foot the body's correction moves out
  // of reach of its leg is dragged (RESULTS.md section 0l).
  bool spread_arrival_error = false;
  // Plant each foot's runs of frames on the floor at one place over each segment
  // (ControllerOptions::plant_feet_over_segment): what the streaming runtime cannot do, as it
  // decides each frame alone.
  bool plant_feet_over_segment = true;
  std::optional<double> trajectory_control;  // tau in [0, 1]; replaces the keys file's
  // How messages name the start and the keys; empty: "<keys file>: start" and
  // "<keys file>: keys[k]" (without the file when the plan has no path).
  std::string start_name;
  std::string key_name;
};

struct KeysGeneration {
  // The model's skeleton in the clips' length unit at the model's frame rate: `context_frames`
  // frames of the start clip, then the start frame and every generated frame up to the last key.
  Clip clip;
  int context_frames = 0;
  std::vector<int> key_frames;          // the frame of `clip` at each key
  std::vector<std::string> key_labels;  // "key 1: run.bvh:30", one per key
  std::vector<ReachError> reach;        // one per key, before the final correction (and after)
  // Every frame of `clip` as world positions and rotations in metres on `skeleton_metres` (for
  // players), and the contacts the output holds per frame (InBetweeningController::held_contacts;
  // empty for the context frames).
  Skeleton skeleton_metres;
  std::vector<GlobalPose> world_frames;
  std::vector<std::vector<float>> contacts;
  int generated_steps = 0;  // frames the model predicted
  int diverged_frames = 0;  // of those, where the model diverged (controller.h)
  double seconds = 0.0;     // wall time of the in-betweening itself
};

// Resolves `plan` against `model` (clips through `clips`, styles by name, placements, pinned
// joints and effectors of partial keys, the path) and in-betweens it. Throws Error naming the key,
// file and line for anything that does not fit: missing clip, frame out of range, another
// skeleton, keys less than a frame apart, unknown style, a joint the model does not have or cannot
// pin (the message lists those it can), an effector out of reach of its limb in the key pose.
//
// A partial key's effector positions are world coordinates, or relative to the start's root when
// its placement is relative; its pinned joints come from its pose after the placement.
KeysGeneration generate_from_keys(const RuntimeModel& model, const KeysFile& plan,
                                  const KeysGenerationOptions& options, ClipFrameCache* clips);

}  // namespace mib

#endif  // MIB_AUTHORING_KEYS_GENERATION_H_
