// The two reference in-betweeners of the LaFAN1 benchmark.
//
//   ZeroVelocityBaseline ("zerovel"): every transition frame repeats the last context frame.
//   InterpolationBaseline ("interp"): local translations are lerped and local quaternions slerped
//     between the last context frame and the target, at weights k / (n + 1), k = 1..n (numpy's
//     linspace(0, 1, n + 2)[1:-1]). The slerp is the reference's: the end is flipped into the
//     start's hemisphere, and nearly equal rotations (1 - |dot| < 0.01) are blended linearly and
//     renormalised, which differs from a true slerp by up to ~1e-4 and matters at the benchmark's
//     precision.
// Only the root's translation moves in LaFAN1; the others are lerped too so that skeletons whose
// files animate every joint's position (Bandai Namco) interpolate them.
#ifndef MIB_EVAL_BASELINES_H_
#define MIB_EVAL_BASELINES_H_

#include <memory>
#include <string>
#include <vector>

#include "mib/core/pose_interpolation.h"  // reference_slerp
#include "mib/eval/in_betweener.h"

namespace mib::eval {

class ZeroVelocityBaseline : public InBetweener {
 public:
  std::string name() const override { return "zerovel"; }
  std::string display_name() const override { return "zero-velocity"; }
  void in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) override;
};

class InterpolationBaseline : public InBetweener {
 public:
  std::string name() const override { return "interp"; }
  std::string display_name() const override { return "interpolation"; }
  void in_between(const InBetweenBatch& batch, std::vector<InBetweenAnswer>* out) override;
};

// The baseline names accepted by make_baseline.
std::vector<std::string> baseline_names();

// "interp" or "zerovel"; throws mib::Error listing the valid names otherwise.
std::unique_ptr<InBetweener> make_baseline(const std::string& name);

}  // namespace mib::eval

#endif  // MIB_EVAL_BASELINES_H_
