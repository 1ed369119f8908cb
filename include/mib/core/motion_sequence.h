// A clip prepared for learning and in-betweening: in metres, at the profile's frame rate,
// optionally mirrored, with its global poses, character roots and contacts computed once.
//
// Phase training, dataset building and evaluation all start from a MotionSequence, so every one of
// them sees exactly the same roots, contacts and velocities.
#ifndef MIB_CORE_MOTION_SEQUENCE_H_
#define MIB_CORE_MOTION_SEQUENCE_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mib/core/character_root.h"
#include "mib/core/clip.h"
#include "mib/core/contacts.h"
#include "mib/core/kinematics.h"
#include "mib/core/profile.h"

namespace mib {

struct MotionSequence {
  Clip clip;  // metres, profile frame rate, mirrored if `mirrored`
  bool mirrored = false;
  std::vector<GlobalPose> poses;  // one per frame
  RootBones root_bones;
  RootSeries roots;
  std::vector<ContactSensor> sensors;        // the profile's contact bones, in profile order
  std::vector<std::vector<float>> contacts;  // [frame][sensor] in {0, 1}

  int num_frames() const { return clip.num_frames(); }
  double fps() const { return clip.fps(); }
};

struct MotionSequenceOptions {
  bool mirrored = false;
  RootSmoothingOptions root_smoothing;
};

// Scales `source` by the profile's unit_scale, resamples it to the profile's frame rate when it
// differs, mirrors it (across the profile's mirror_axis, pairing joints by the profile's
// mirror_pairs, or by name when the profile lists none), makes its quaternions continuous and
// computes poses, roots and contacts. False with *error when the profile does not fit the skeleton
// or the clip is empty or invalid.
bool build_motion_sequence(const Clip& source, const SkeletonProfile& profile,
                           const MotionSequenceOptions& options, MotionSequence* out,
                           std::string* error);

// Velocity of every joint in the character's root frame, the Periodic Autoencoder's input:
// v_j(i) = (p_j(i) in root(i) - p_j(i-1) in root(i-1)) * fps, with a forward difference on the
// first frame. Rows are frames; columns are joint-major (x, y, z) per joint. Metres per second.
Eigen::MatrixXf root_relative_joint_velocities(const MotionSequence& sequence);

}  // namespace mib

#endif  // MIB_CORE_MOTION_SEQUENCE_H_
