// The reference's optimiser (reference-system.md section 5.3), used by the PAE and the
// in-betweening trainings: AdamW whose decoupled weight decay is applied first and is not scaled by
// the learning rate; the cosine schedule with warm restarts (mib/train/schedule.h) sets both the
// learning rate and the decay before every batch.
//
// Implemented by hand rather than with torch::optim::AdamW, whose decay is p *= 1 - lr * wd (scaled
// by the learning rate, so the reference's decay would need wd / lr there) and whose epsilon is
// added after the bias correction of sqrt(v); this class reproduces the reference update exactly.
#ifndef MIB_SRC_TRAIN_ADAMW_RESTARTS_H_
#define MIB_SRC_TRAIN_ADAMW_RESTARTS_H_

#include <torch/serialize/archive.h>

#include <vector>

#include "mib/train/schedule.h"

namespace mib::train {

class AdamWRestarts {
 public:
  explicit AdamWRestarts(std::vector<torch::Tensor> parameters, double beta1 = 0.9,
                         double beta2 = 0.999, double epsilon = 1e-8);

  void zero_grad();
  // One update of every parameter with a gradient:
  //   m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2;  p *= 1 - wd;
  //   p -= lr sqrt(1 - b2^t) / (1 - b1^t) * m / (sqrt(v) + eps).
  void step(const ScheduleValues& values);
  long long steps() const { return steps_; }

  // The moments and the step count, under `archive`'s keys "steps", "m<i>", "v<i>".
  void save(torch::serialize::OutputArchive& archive) const;
  // Throws mib::Error if the archive's state does not match these parameters.
  void load(torch::serialize::InputArchive& archive);

 private:
  std::vector<torch::Tensor> parameters_;
  std::vector<torch::Tensor> first_moments_;
  std::vector<torch::Tensor> second_moments_;
  // sqrt(v) + eps, kept between steps: allocating a fresh tensor of a large layer every step costs
  // page faults (tens of milliseconds) with glibc's allocator.
  std::vector<torch::Tensor> denominators_;
  double beta1_, beta2_, epsilon_;
  long long steps_ = 0;
};

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_ADAMW_RESTARTS_H_
