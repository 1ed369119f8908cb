// Per-(joint, axis) mean and standard deviation of global joint positions over training windows:
// the statistics with which the LaFAN1 L2P metric z-scores positions.
//
// The reference takes numpy's mean and std over all frames of all (canonicalised) training
// windows; numpy's std is the population one (divides by N), which is the default here. Lengths
// are in the clip's units. Accumulation is in double with a shifted (first-sample) origin, so
// positions metres away from the origin lose no precision.
#ifndef MIB_EVAL_POSITION_STATS_H_
#define MIB_EVAL_POSITION_STATS_H_

#include <vector>

#include "mib/eval/global_motion.h"

namespace mib::eval {

struct PositionStats {
  std::vector<Vec3> mean;  // per joint
  std::vector<Vec3> std;   // per joint; a zero spread is stored as 1 (see finish())
  long long samples = 0;   // frames accumulated
};

class PositionStatsAccumulator {
 public:
  explicit PositionStatsAccumulator(int num_joints);

  void add(const GlobalMotion& motion);

  // `sample_std` divides by N - 1 instead of N. A (joint, axis) that never varies (a joint pinned
  // at the origin) gets std 1, so that z-scoring stays finite and such a coordinate scores its raw
  // error; the reference would divide by zero there.
  PositionStats finish(bool sample_std = false) const;

 private:
  int num_joints_;
  long long count_ = 0;
  std::vector<Vec3> shift_, sum_, sum_sq_;
};

}  // namespace mib::eval

#endif  // MIB_EVAL_POSITION_STATS_H_
