// The learning-rate and weight-decay schedule of PAE training (reference-system.md section 5.3):
// cosine annealing with warm restarts, evaluated before every batch.
//
// Cycles last restart_period, restart_period * restart_multiplier, ... epochs (10, 20, 40, ... by
// default, so restarts fall after epochs 10, 30 and 70). Within a cycle of T_i epochs,
//   eta = 0.5 (1 + cos(pi t_cur / T_i)),  t_cur = epochs into the cycle + fraction of this epoch,
//   lr  = min_lr + (lr - min_lr) eta,
//   wd  = wd eta sqrt(B / (N T_i)),        N = windows per epoch, B = batch size.
// The fraction of batch b of n is b / n (the reference's linspace over n + 1 points).
#ifndef MIB_TRAIN_PAE_SCHEDULE_H_
#define MIB_TRAIN_PAE_SCHEDULE_H_

#include "mib/train/pae_options.h"

namespace mib::train {

struct ScheduleValues {
  double learning_rate = 0.0;
  double weight_decay = 0.0;  // decoupled: p *= 1 - weight_decay, not scaled by the learning rate
};

// The schedule at `fraction` (in [0, 1)) of epoch `epoch` (0-based).
ScheduleValues cosine_restart_schedule(const PaeOptions& options, int epoch, double fraction,
                                       long long windows_per_epoch);

}  // namespace mib::train

#endif  // MIB_TRAIN_PAE_SCHEDULE_H_
