// NPSS with the reference's real-part power spectrum, on signals small enough to work by hand.
#include "mib/eval/npss.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mib/core/rotation.h"

namespace mib::eval {
namespace {

TEST(DftReal, ImpulseGivesCosines) {
  Eigen::MatrixXd signal = Eigen::MatrixXd::Zero(4, 1);
  signal(1, 0) = 1.0;
  // X_k = exp(-2 pi i k / 4): real parts cos(pi k / 2). The magnitude would be 1 everywhere.
  const Eigen::MatrixXd real = dft_real(signal);
  EXPECT_NEAR(real(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(real(1, 0), 0.0, 1e-15);
  EXPECT_NEAR(real(2, 0), -1.0, 1e-15);
  EXPECT_NEAR(real(3, 0), 0.0, 1e-15);
}

TEST(DftReal, MatchesTheDefinitionOnALongSignal) {
  const int length = 120;
  Eigen::MatrixXd signal(length, 2);
  for (int t = 0; t < length; ++t) {
    signal(t, 0) = std::sin(0.3 * t) + 0.1 * t;
    signal(t, 1) = std::cos(0.05 * t * t);
  }
  const Eigen::MatrixXd real = dft_real(signal);
  for (const int k : {0, 1, 7, 59, 60, 119}) {
    for (int d = 0; d < 2; ++d) {
      double expected = 0.0;
      for (int t = 0; t < length; ++t)
        expected += signal(t, d) * std::cos(2.0 * kPi * k * t / length);
      EXPECT_NEAR(real(k, d), expected, 1e-9);
    }
  }
}

TEST(Npss, IdenticalSequencesScoreZero) {
  Eigen::MatrixXd signal(30, 8);
  for (int t = 0; t < 30; ++t) {
    for (int d = 0; d < 8; ++d) signal(t, d) = std::sin(0.2 * t * (d + 1)) + 0.5;
  }
  MeanAccumulator npss;
  accumulate_npss(signal, signal, &npss);
  EXPECT_EQ(npss.mean(), 0.0);
  EXPECT_NEAR(npss.weight, dft_real(signal).array().square().sum(), 1e-9);
}

TEST(Npss, HandComputedPair) {
  // Truth [1, 0]: real DFT [1, 1], normalised power [.5, .5], cumulative [.5, 1].
  // Predicted [1, 1]: real DFT [2, 0], normalised power [1, 0], cumulative [1, 1].
  // EMD = |1 - .5| + |1 - 1| = 0.5, weighted by the truth's power 2. A second dimension with zero
  // power in the truth has weight 0 and does not change the mean.
  Eigen::MatrixXd truth(2, 2);
  truth << 1.0, 0.0, 0.0, 0.0;
  Eigen::MatrixXd predicted(2, 2);
  predicted << 1.0, 0.0, 1.0, 0.0;
  MeanAccumulator npss;
  accumulate_npss(truth, predicted, &npss);
  EXPECT_NEAR(npss.mean(), 0.5, 1e-15);
  EXPECT_NEAR(npss.weight, 2.0, 1e-15);
}

TEST(Npss, FlattensQuaternionsJointMajorWxyz) {
  GlobalMotion motion;
  motion.num_frames = 1;
  motion.num_joints = 2;
  motion.rotations = {Quat(1, 0, 0, 0), Quat(0.5, 0.5, 0.5, 0.5)};
  motion.positions.assign(2, Vec3::Zero());
  const Eigen::MatrixXd flat = flattened_quaternions(motion);
  ASSERT_EQ(flat.cols(), 8);
  EXPECT_EQ(flat(0, 0), 1.0);
  EXPECT_EQ(flat(0, 1), 0.0);
  EXPECT_EQ(flat(0, 4), 0.5);
}

}  // namespace
}  // namespace mib::eval
