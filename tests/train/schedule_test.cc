// The cosine schedule with warm restarts: values at cycle starts, middles and restarts.
#include "mib/train/schedule.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mib/train/pae_options.h"

namespace mib::train {
namespace {

TEST(PaeSchedule, FollowsTheReferenceCycles) {
  const PaeOptions options = default_options();
  const long long n = 100'000;
  const double decay = 1e-4 * std::sqrt(32.0 / (n * 10.0));
  ScheduleValues v = cosine_restart_schedule(options, 0, 0.0, n);
  EXPECT_DOUBLE_EQ(v.learning_rate, 1e-4);
  EXPECT_DOUBLE_EQ(v.weight_decay, decay);
  // Halfway through the first 10-epoch cycle: eta = 0.5.
  v = cosine_restart_schedule(options, 5, 0.0, n);
  EXPECT_NEAR(v.learning_rate, 1e-7 + (1e-4 - 1e-7) * 0.5, 1e-15);
  EXPECT_NEAR(v.weight_decay, 0.5 * decay, 1e-15);
  // The end of the cycle nears the minimum; epoch 10 restarts a 20-epoch cycle at the peak.
  v = cosine_restart_schedule(options, 9, 0.999, n);
  EXPECT_LT(v.learning_rate, 2e-7);
  v = cosine_restart_schedule(options, 10, 0.0, n);
  EXPECT_DOUBLE_EQ(v.learning_rate, 1e-4);
  EXPECT_DOUBLE_EQ(v.weight_decay, 1e-4 * std::sqrt(32.0 / (n * 20.0)));
  v = cosine_restart_schedule(options, 20, 0.0, n);  // halfway through epochs 10-29
  EXPECT_NEAR(v.learning_rate, 1e-7 + (1e-4 - 1e-7) * 0.5, 1e-15);
  // Restarts after epochs 10, 30 and 70.
  EXPECT_DOUBLE_EQ(cosine_restart_schedule(options, 30, 0.0, n).learning_rate, 1e-4);
  EXPECT_DOUBLE_EQ(cosine_restart_schedule(options, 70, 0.0, n).learning_rate, 1e-4);
  EXPECT_LT(cosine_restart_schedule(options, 69, 0.9, n).learning_rate, 1e-6);
}

TEST(PaeSchedule, FractionMovesWithinAnEpoch) {
  PaeOptions options;
  options.restart_period = 1;
  options.restart_multiplier = 1;  // a restart every epoch
  const double start = cosine_restart_schedule(options, 3, 0.0, 1000).learning_rate;
  const double middle = cosine_restart_schedule(options, 3, 0.5, 1000).learning_rate;
  EXPECT_DOUBLE_EQ(start, 1e-4);
  EXPECT_NEAR(middle, 1e-7 + (1e-4 - 1e-7) * 0.5, 1e-15);
}

}  // namespace
}  // namespace mib::train
