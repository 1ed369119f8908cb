// Evaluation protocols: how test windows are cut, which frames each method fills in, and what is
// scored. Both use the LaFAN1 canonicalisation (lafan1_windows.h) and frame roles: frames 0-9 are
// the context, 10..9+n the transition (the only frames scored), 10+n the target keyframe.
//
//   lafan1 (standard): exactly the benchmark of Harvey et al. 2020 (docs: benchmarks.md 1).
//     Training statistics from windows 50/20 of the training files; test windows 65/40, each
//     canonicalised whole and then scored on its first n + 11 frames for n in {5, 15, 30, 45}.
//     Root joint 0 with facing axis (0, 1, 0); forward kinematics with the bone offsets of the
//     first frame of the first training window. Reports L2Q, L2P, NPSS.
//   long: transitions of 30..120 frames (paper Table 3). Test windows of n + 20 frames every 40,
//     canonicalised on the profile's root bone (facing axis from derive_facing_axis); statistics
//     from windows 50/20 of the training files; forward kinematics with the poses' own
//     translations (so multi-actor sets keep each actor's bones). Reports L2Q, L2P, NPSS, foot
//     skate and angular joint updates (both beside the ground truth's) and target reach before
//     any final correction (InBetweenAnswer::arrival against the keyframe).
//     Needs a profile for units and feet; without one it is derived from the first test clip.
//
// The caller owns clips and methods. Evaluation is deterministic for deterministic methods.
#ifndef MIB_EVAL_PROTOCOL_H_
#define MIB_EVAL_PROTOCOL_H_

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mib/core/profile.h"
#include "mib/eval/eval_clips.h"
#include "mib/eval/in_betweener.h"
#include "mib/eval/results.h"

namespace mib::eval {

enum class Protocol { kLafan1, kLong };

// "lafan1" or "long"; throws mib::Error otherwise.
Protocol parse_protocol(const std::string& name);
std::string protocol_name(Protocol protocol);
std::vector<int> default_lengths(Protocol protocol);

struct EvalOptions {
  Protocol protocol = Protocol::kLafan1;
  std::vector<int> lengths;                // empty: the protocol's
  std::optional<SkeletonProfile> profile;  // long: units and feet (derived when absent)
  bool sample_std = false;                 // L2P statistics with N - 1 (the reference uses N)
  int batch_size = 256;                    // windows handed to a method at once
};

// Called as work advances: (what, done, total), e.g. ("n=30 interp", 1200, 4000).
using EvalProgress = std::function<void(const std::string& stage, long long done, long long total)>;

// Runs every method over the test windows. Throws mib::Error for unusable input: no windows, clips
// whose skeletons differ (by joint names), mixed frame rates, lengths the protocol cannot score,
// a method returning the wrong number of poses.
EvalResults evaluate(const std::vector<EvalClip>& train, const std::vector<EvalClip>& test,
                     const std::vector<InBetweener*>& methods, const EvalOptions& options,
                     const EvalProgress& progress = {});

}  // namespace mib::eval

#endif  // MIB_EVAL_PROTOCOL_H_
