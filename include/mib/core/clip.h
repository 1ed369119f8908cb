// A clip: a skeleton and a sequence of poses sampled at a fixed frame time.
#ifndef MIB_CORE_CLIP_H_
#define MIB_CORE_CLIP_H_

#include <string>
#include <vector>

#include "mib/core/pose.h"
#include "mib/core/skeleton.h"

namespace mib {

struct Clip {
  Skeleton skeleton;
  std::vector<Pose> frames;
  double frame_time = 1.0 / 30.0;  // seconds per frame, > 0

  int num_frames() const { return static_cast<int>(frames.size()); }
  double fps() const { return 1.0 / frame_time; }
  double duration_s() const { return frame_time * num_frames(); }

  // Checks that the skeleton is valid, the frame time is positive and finite, and every frame has
  // one finite, unit rotation and one finite translation per joint. Empty string if valid.
  std::string validate() const;
};

}  // namespace mib

#endif  // MIB_CORE_CLIP_H_
