#include "mib/core/filter.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mib {
namespace {

constexpr double kTwoPi = 6.283185307179586;

Eigen::MatrixXf sine(int n, double rate, double hz, double phase = 0.0) {
  Eigen::MatrixXf s(n, 1);
  for (int i = 0; i < n; ++i)
    s(i, 0) = static_cast<float>(std::sin(kTwoPi * hz * i / rate + phase));
  return s;
}

TEST(Butterworth, PassesLowFrequenciesWithoutLag) {
  const Eigen::MatrixXf slow = sine(300, 30.0, 0.5);
  const Eigen::MatrixXf filtered = butterworth_lowpass_zero_phase(slow, 30.0, 3.25);
  // Away from the ends the slow wave is untouched: no attenuation and no phase shift.
  for (int i = 30; i < 270; ++i) EXPECT_NEAR(filtered(i, 0), slow(i, 0), 0.01) << i;
}

TEST(Butterworth, RemovesHighFrequencies) {
  const Eigen::MatrixXf fast = sine(300, 30.0, 12.0);
  const Eigen::MatrixXf filtered = butterworth_lowpass_zero_phase(fast, 30.0, 3.25);
  for (int i = 30; i < 270; ++i) EXPECT_LT(std::abs(filtered(i, 0)), 0.02) << i;
}

TEST(Butterworth, CutoffIsHalfPowerPoint) {
  // Run forwards and backwards, the gain at the cut-off is 1/sqrt(2) squared = 0.5.
  const Eigen::MatrixXf wave = sine(600, 30.0, 3.0);
  const Eigen::MatrixXf filtered = butterworth_lowpass_zero_phase(wave, 30.0, 3.0);
  // Compare RMS over whole periods: samples at 10 per cycle never land on the peak itself.
  double in = 0.0, out = 0.0;
  for (int i = 100; i < 500; ++i) {
    in += wave(i, 0) * wave(i, 0);
    out += filtered(i, 0) * filtered(i, 0);
  }
  EXPECT_NEAR(std::sqrt(out / in), 0.5, 0.005);
}

TEST(Butterworth, ConstantsAndEdgeCases) {
  Eigen::MatrixXf constant = Eigen::MatrixXf::Constant(20, 3, 2.5f);
  EXPECT_TRUE(butterworth_lowpass_zero_phase(constant, 30.0, 2.0).isApprox(constant, 1e-5f));
  Eigen::MatrixXf one = Eigen::MatrixXf::Constant(1, 2, 1.0f);
  EXPECT_EQ(butterworth_lowpass_zero_phase(one, 30.0, 2.0), one);
  const Eigen::MatrixXf wave = sine(50, 30.0, 5.0);
  EXPECT_EQ(butterworth_lowpass_zero_phase(wave, 30.0, 15.0), wave);  // at Nyquist: unchanged
}

}  // namespace
}  // namespace mib
