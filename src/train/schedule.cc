#include "mib/train/schedule.h"

#include <algorithm>
#include <cmath>

namespace mib::train {

ScheduleValues cosine_restart_schedule(const ScheduleSettings& settings, int epoch, double fraction,
                                       long long samples_per_epoch) {
  long long cycle_start = 0;
  long long cycle_length = settings.restart_period;
  while (epoch >= cycle_start + cycle_length) {
    cycle_start += cycle_length;
    cycle_length *= settings.restart_multiplier;
  }
  const double length = static_cast<double>(cycle_length);
  const double t_cur = static_cast<double>(epoch - cycle_start) + fraction;
  const double eta = 0.5 * (1.0 + std::cos(M_PI * t_cur / length));
  ScheduleValues values;
  values.learning_rate =
      settings.min_learning_rate + (settings.learning_rate - settings.min_learning_rate) * eta;
  values.weight_decay = settings.weight_decay * eta *
                        std::sqrt(static_cast<double>(settings.batch_size) /
                                  (static_cast<double>(std::max(1LL, samples_per_epoch)) * length));
  return values;
}

}  // namespace mib::train
