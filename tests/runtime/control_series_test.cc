// The controller's time series: sizes, shifting and interpolation between keys.
#include "mib/runtime/control_series.h"

#include <gtest/gtest.h>

namespace mib {
namespace {

TEST(ControlSeries, KeysSitEverySixthOfASecond) {
  const FeatureDims dims{.joints = 1, .contacts = 2, .phase_channels = 1, .styles = 1};
  const ControlSeries at30(dims, 30.0);
  EXPECT_EQ(at30.samples(), 61);
  EXPECT_EQ(at30.pivot(), 30);
  EXPECT_EQ(at30.key_sample(12), 60);
  EXPECT_DOUBLE_EQ(at30.sample_time(60), 1.0);
  const ControlSeries at60(dims, 60.0);
  EXPECT_EQ(at60.samples(), 121);
  EXPECT_EQ(at60.samples_per_key(), 10);
}

TEST(ControlSeries, ShiftsThePastAndInterpolatesTheFuture) {
  const FeatureDims dims{.joints = 1, .contacts = 1, .phase_channels = 1, .styles = 1};
  ControlSeries series(dims, 30.0);
  for (int i = 0; i < series.samples(); ++i) {
    series.root(i).position = Vec3(i, 0, 0);
    series.style(i)[0] = static_cast<float>(i);
    series.phase(i, 0).phase = 0.01f * static_cast<float>(i);
  }
  for (int i = 0; i <= series.pivot(); ++i) series.contacts(i)[0] = static_cast<float>(i);
  series.shift_trajectory();
  EXPECT_EQ(series.root(0).position.x(), 1.0);
  EXPECT_EQ(series.root(60).position.x(), 60.0);  // the last sample is kept
  EXPECT_EQ(series.style(29)[0], 30.0f);
  series.shift_phases_and_contacts();
  EXPECT_FLOAT_EQ(series.phase(29, 0).phase, 0.30f);
  EXPECT_FLOAT_EQ(series.phase(31, 0).phase, 0.31f);  // the future is not shifted
  EXPECT_EQ(series.contacts(29)[0], 30.0f);

  // Keys 6 and 7 at phases 0.9 and 0.1: the samples between advance forward through 1.0.
  series.phase(30, 0).phase = 0.9f;
  series.phase(35, 0).phase = 0.1f;
  series.root(30).position = Vec3(0, 0, 0);
  series.root(35).position = Vec3(5, 0, 0);
  series.root(30).rotation = quat_from_yaw(0.0);
  series.root(35).rotation = quat_from_yaw(kPi / 2);
  series.interpolate_future_keys();
  EXPECT_NEAR(series.phase(32, 0).phase, 0.98f, 1e-6);
  EXPECT_NEAR(series.phase(33, 0).phase, 0.02f, 1e-6);
  EXPECT_NEAR(series.root(31).position.x(), 1.0, 1e-12);
  EXPECT_NEAR(series.root(32).forward().dot(Vec3(std::sqrt(0.5), 0, std::sqrt(0.5))), 1.0, 0.05);

  Trajectory keys;
  std::vector<float> styles(13);
  series.keys(&keys, styles);
  EXPECT_EQ(keys[7].position.x(), 5.0);
  std::vector<float> contacts(7);
  series.key_contacts(contacts);
  EXPECT_EQ(contacts[6], series.contacts(30)[0]);
}

}  // namespace
TEST(ControlSeries, ExtrapolatesPastPhasesAsOnePeriodicMotion) {
  const FeatureDims dims{.joints = 1, .contacts = 1, .phase_channels = 2, .styles = 0};
  ControlSeries series(dims, 30.0);
  const int first = series.pivot() - 8;
  series.phase(first, 0) = PhaseSample{.phase = 0.1f, .frequency = 1.5f, .amplitude = 0.7f};
  series.phase(first, 1) = PhaseSample{.phase = 0.9f, .frequency = 0.0f, .amplitude = 0.2f};
  series.phase(first + 1, 0) = PhaseSample{.phase = 0.3f, .frequency = 2.0f, .amplitude = 0.4f};
  series.extrapolate_past_phases(first);
  // 1.5 Hz, 3 frames (0.1 s) back: 0.15 of a cycle earlier, wrapped into [0, 1).
  EXPECT_NEAR(series.phase(first - 3, 0).phase, 0.95f, 1e-6);
  EXPECT_EQ(series.phase(first - 3, 0).amplitude, 0.7f);
  EXPECT_EQ(series.phase(first - 3, 0).frequency, 1.5f);
  EXPECT_NEAR(series.phase(0, 0).phase, wrap_phase(0.1 - 1.5 * first / 30.0), 1e-6);
  EXPECT_EQ(series.phase(0, 1).phase, 0.9f);  // a still channel stays where it is
  EXPECT_EQ(series.phase(0, 1).amplitude, 0.2f);
  EXPECT_EQ(series.phase(first + 1, 0).phase, 0.3f);  // later samples are left alone
}

}  // namespace mib
