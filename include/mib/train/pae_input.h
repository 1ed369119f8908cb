// The Periodic Autoencoder's input: per clip, the low-passed velocity curves of every joint in the
// character's root frame, and the windows cut from them.
//
// Curves are matrices with one row per frame and 3J columns, joint-major (x, y, z per joint), in
// metres per second; they come from root_relative_joint_velocities (core/motion_sequence.h) and
// the zero-phase Butterworth low-pass (core/filter.h), so training, extraction and any later
// consumer see the same numbers. A window is [3J, T]: channel-major, time contiguous per channel,
// centred on its frame, with frame indices clamped at the clip's ends (the first and last frames
// repeat), as the reference does.
#ifndef MIB_TRAIN_PAE_INPUT_H_
#define MIB_TRAIN_PAE_INPUT_H_

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "mib/core/motion_sequence.h"
#include "mib/core/profile.h"

namespace mib::train {

// Low-passed root-relative joint velocities of a sequence; cutoff_hz = 0 leaves them unfiltered.
Eigen::MatrixXf pae_input_curves(const MotionSequence& sequence, double cutoff_hz);

// Copies the window of `samples` (odd) frames centred on `frame` into out[channel * samples + t].
void copy_pae_window(const Eigen::MatrixXf& curves, int frame, int samples, float* out);

// One clip's curves, original or mirrored.
struct PaeClip {
  std::string path;  // the BVH file
  bool mirrored = false;
  int num_joints = 0;
  Eigen::MatrixXf curves;  // frames x 3J
};

// Called after each file with (files done, files total); serialised, from the reading threads.
using PaeReadProgress = std::function<void(int done, int total)>;

// Reads every BVH file on `threads` threads and builds its motion sequence under `profile`
// (metres, the profile's frame rate), once as captured and, with `mirrored`, once mirrored
// (original then mirror, files in the order given). Throws mib::Error naming the file when it
// cannot be read or the profile does not fit its skeleton, or when two files have different joint
// counts (one PAE reads one skeleton).
std::vector<PaeClip> read_pae_clips(const std::vector<std::string>& paths,
                                    const SkeletonProfile& profile, double cutoff_hz, bool mirrored,
                                    int threads = 2, const PaeReadProgress& progress = {});

}  // namespace mib::train

#endif  // MIB_TRAIN_PAE_INPUT_H_
