// Contact phases on synthetic contact signals: the sinusoid fit, a square wave of known period,
// silent sensors and degenerate clips.
#include "mib/core/contact_phases.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace mib {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kFps = 30.0;

// contacts[frame][sensor]: sensor 0 alternates at `hz` with duty `duty`, sensor 1 never touches
// the ground and sensor 2 always does.
std::vector<std::vector<float>> square_wave(int frames, double hz, double duty = 0.5) {
  std::vector<std::vector<float>> contacts(frames, std::vector<float>(3, 0.0f));
  for (int i = 0; i < frames; ++i) {
    const double cycle = hz * i / kFps;
    contacts[i][0] = cycle - std::floor(cycle) < duty ? 1.0f : 0.0f;
    contacts[i][2] = 1.0f;
  }
  return contacts;
}

bool all_finite(const PhaseSeries& series) {
  return series.phase.allFinite() && series.frequency.allFinite() && series.amplitude.allFinite() &&
         series.offset.allFinite();
}

TEST(FitSinusoid, RecoversAPureSinusoid) {
  std::vector<double> y(90);
  for (int j = 0; j < 90; ++j) {
    const double t = (j - 40) / kFps;
    y[j] = 0.8 * std::sin(kTwoPi * (1.3 * t - 0.2)) + 0.1;
  }
  const SinusoidFit fit = fit_sinusoid(y, 10, 70, 40, kFps);
  EXPECT_NEAR(fit.frequency, 1.3, 1e-3);
  EXPECT_NEAR(fit.amplitude, 0.8, 1e-3);
  EXPECT_NEAR(fit.shift, 0.2, 1e-3);
  EXPECT_NEAR(fit.offset, 0.1, 1e-3);
  EXPECT_LT(fit.residual, 1e-4);
}

TEST(FitSinusoid, KeepsAmplitudeAndOffsetWithinTheirBounds) {
  // Half a slow cycle: unbounded least squares would explain it with a huge wave.
  std::vector<double> y(20);
  for (int j = 0; j < 20; ++j) y[j] = j / 19.0;
  const SinusoidFit fit = fit_sinusoid(y, 0, 19, 10, kFps);
  EXPECT_LE(fit.amplitude, 1.0 + 1e-9);
  EXPECT_GE(fit.offset, 0.0);
  EXPECT_LE(fit.offset, 1.0);
  EXPECT_GE(fit.frequency, 0.25);
  EXPECT_LE(fit.frequency, 4.0);
  EXPECT_GT(fit.shift, -0.5);
  EXPECT_LE(fit.shift, 0.5);
}

TEST(FitSinusoid, FlatAndShortWindowsHaveNoCycle) {
  const std::vector<double> flat(30, 0.7);
  const SinusoidFit fit = fit_sinusoid(flat, 0, 29, 15, kFps);
  EXPECT_EQ(fit.amplitude, 0.0);
  EXPECT_EQ(fit.frequency, 0.0);
  EXPECT_NEAR(fit.offset, 0.7, 1e-12);
  const std::vector<double> short_window = {0.0, 1.0, 0.0};
  EXPECT_EQ(fit_sinusoid(short_window, 0, 2, 1, kFps).amplitude, 0.0);
}

TEST(ContactPhases, SquareWaveGivesItsFrequencyAndAnAdvancingPhase) {
  const int frames = 600;
  const auto contacts = square_wave(frames, 1.2);
  const Eigen::MatrixXd speeds = Eigen::MatrixXd::Ones(frames, 3);
  const PhaseSeries series = contact_phases(contacts, speeds, kFps);
  ASSERT_EQ(series.num_frames(), frames);
  ASSERT_EQ(series.num_channels(), 3);
  EXPECT_TRUE(all_finite(series));
  EXPECT_EQ(series.fps, kFps);
  // The interior, away from the one-sided windows at the ends.
  for (int i = 60; i < frames - 60; ++i) {
    EXPECT_NEAR(series.frequency(i, 0), 1.2, 0.05 * 1.2) << i;
    const float step = phase_difference(series.phase(i - 1, 0), series.phase(i, 0));
    EXPECT_GT(step, 0.0f) << i;
    // One frame's advance is F / fps = 0.04 cycles.
    EXPECT_NEAR(step, 1.2 / kFps, 0.02) << i;
    EXPECT_GT(series.amplitude(i, 0), 0.5) << i;
  }
  // The phase is locked to the contacts: the same phase at every contact onset.
  std::vector<float> onset_phases;
  for (int i = 60; i < frames - 60; ++i) {
    if (contacts[i][0] > 0.5f && contacts[i - 1][0] < 0.5f)
      onset_phases.push_back(series.phase(i, 0));
  }
  ASSERT_GE(onset_phases.size(), 10u);
  for (const float p : onset_phases) EXPECT_NEAR(phase_difference(onset_phases[0], p), 0.0, 0.05);
}

TEST(ContactPhases, UnevenDutyCycleStillGivesTheStepRate) {
  // Feet are on the ground about 60 % of a walking cycle.
  const int frames = 450;
  const PhaseSeries series =
      contact_phases(square_wave(frames, 0.9, 0.6), Eigen::MatrixXd::Ones(frames, 3), kFps);
  for (int i = 60; i < frames - 60; ++i) EXPECT_NEAR(series.frequency(i, 0), 0.9, 0.05 * 0.9) << i;
}

TEST(ContactPhases, SilentSensorsHaveZeroAmplitudeAndFiniteValues) {
  const int frames = 300;
  const PhaseSeries series =
      contact_phases(square_wave(frames, 1.0), Eigen::MatrixXd::Constant(frames, 3, 2.0), kFps);
  EXPECT_TRUE(all_finite(series));
  for (const int s : {1, 2}) {
    for (int i = 0; i < frames; ++i) {
      EXPECT_EQ(series.amplitude(i, s), 0.0f) << s << " " << i;
      EXPECT_GE(series.phase(i, s), 0.0f);
      EXPECT_LT(series.phase(i, s), 1.0f);
      EXPECT_GE(series.frequency(i, s), 0.0f);
    }
  }
}

TEST(ContactPhases, AmplitudeFollowsTheSensorSpeedAndFadesWhenContactsStop) {
  const int frames = 600;
  auto contacts = square_wave(frames, 1.0);
  for (int i = 300; i < frames; ++i) contacts[i][0] = 1.0f;  // stops, standing
  const Eigen::MatrixXd slow = Eigen::MatrixXd::Ones(frames, 3);
  const PhaseSeries a = contact_phases(contacts, slow, kFps);
  const PhaseSeries b = contact_phases(contacts, 3.0 * slow, kFps);
  EXPECT_TRUE(all_finite(a));
  for (int i = 0; i < frames; ++i) EXPECT_NEAR(b.amplitude(i, 0), 3.0f * a.amplitude(i, 0), 1e-4);
  EXPECT_GT(a.amplitude(150, 0), 0.5f);
  for (int i = 420; i < frames; ++i) EXPECT_LT(a.amplitude(i, 0), 1e-3f) << i;
}

TEST(ContactPhases, TinyAndEmptyInputs) {
  for (const int frames : {0, 1, 2, 5}) {
    const PhaseSeries series =
        contact_phases(square_wave(frames, 1.0), Eigen::MatrixXd::Ones(frames, 3), kFps);
    EXPECT_EQ(series.num_frames(), frames);
    EXPECT_TRUE(all_finite(series)) << frames;
  }
  // No speeds: the amplitude is the fitted wave's alone. No frame rate: zeros.
  const PhaseSeries unweighted = contact_phases(square_wave(200, 1.0), Eigen::MatrixXd(), kFps);
  EXPECT_TRUE(all_finite(unweighted));
  EXPECT_GT(unweighted.amplitude(100, 0), 0.5f);
  const PhaseSeries no_rate = contact_phases(square_wave(50, 1.0), Eigen::MatrixXd(), 0.0);
  EXPECT_TRUE(all_finite(no_rate));
  EXPECT_EQ(no_rate.amplitude.maxCoeff(), 0.0f);
}

}  // namespace
}  // namespace mib
