// The learning-rate and weight-decay schedule of both trainings, the Periodic Autoencoder and the
// in-betweening network (reference-system.md section 5.3): cosine annealing with warm restarts,
// evaluated before every batch.
//
// Cycles last restart_period, restart_period * restart_multiplier, ... epochs (10, 20, 40, ... by
// default, so restarts fall after epochs 10, 30 and 70). Within a cycle of T_i epochs,
//   eta = 0.5 (1 + cos(pi t_cur / T_i)),  t_cur = epochs into the cycle + fraction of this epoch,
//   lr  = min_lr + (lr - min_lr) eta,
//   wd  = wd eta sqrt(B / (N T_i)),        N = samples (windows) per epoch, B = batch size.
// The fraction of batch b of n is b / n (the reference's linspace over n + 1 points).
#ifndef MIB_TRAIN_SCHEDULE_H_
#define MIB_TRAIN_SCHEDULE_H_

namespace mib::train {

struct ScheduleValues {
  double learning_rate = 0.0;
  double weight_decay = 0.0;  // decoupled: p *= 1 - weight_decay, not scaled by the learning rate
};

struct ScheduleSettings {
  double learning_rate = 1e-4;  // peak
  double min_learning_rate = 1e-7;
  double weight_decay = 1e-4;
  int restart_period = 10;  // epochs of the first cycle
  int restart_multiplier = 2;
  int batch_size = 32;
};

// The schedule at `fraction` (in [0, 1)) of epoch `epoch` (0-based).
ScheduleValues cosine_restart_schedule(const ScheduleSettings& settings, int epoch, double fraction,
                                       long long samples_per_epoch);

// The same for any options struct with the fields of ScheduleSettings (PaeOptions, MoeConfig).
template <typename Options>
ScheduleValues cosine_restart_schedule(const Options& options, int epoch, double fraction,
                                       long long samples_per_epoch) {
  ScheduleSettings settings;
  settings.learning_rate = options.learning_rate;
  settings.min_learning_rate = options.min_learning_rate;
  settings.weight_decay = options.weight_decay;
  settings.restart_period = options.restart_period;
  settings.restart_multiplier = options.restart_multiplier;
  settings.batch_size = options.batch_size;
  return cosine_restart_schedule(settings, epoch, fraction, samples_per_epoch);
}

}  // namespace mib::train

#endif  // MIB_TRAIN_SCHEDULE_H_
