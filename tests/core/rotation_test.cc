#include "mib/core/rotation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mib {
namespace {

void expect_same_rotation(const Quat& a, const Quat& b, double tolerance) {
  EXPECT_NEAR(std::abs(a.dot(b)), 1.0, tolerance)
      << a.coeffs().transpose() << " vs " << b.coeffs().transpose();
}

TEST(EulerOrder, ParsesPermutationsOnly) {
  EulerOrder order;
  ASSERT_TRUE(EulerOrder::parse("zxy", &order));
  EXPECT_EQ(order.axes, (std::array<int, 3>{2, 0, 1}));
  EXPECT_EQ(order.name(), "ZXY");
  EXPECT_FALSE(EulerOrder::parse("XXY", &order));
  EXPECT_FALSE(EulerOrder::parse("XY", &order));
  EXPECT_FALSE(EulerOrder::parse("XYW", &order));
}

TEST(Rotation, AxisAngleMatchesHandValues) {
  // 90 degrees about Z takes X to Y; about X takes Y to Z; about Y takes Z to X.
  EXPECT_TRUE((quat_from_axis_angle(2, kPi / 2) * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
  EXPECT_TRUE((quat_from_axis_angle(0, kPi / 2) * Vec3::UnitY()).isApprox(Vec3::UnitZ(), 1e-12));
  EXPECT_TRUE((quat_from_axis_angle(1, kPi / 2) * Vec3::UnitZ()).isApprox(Vec3::UnitX(), 1e-12));
  const Quat q = quat_from_axis_angle(1, kPi / 3);
  EXPECT_NEAR(q.w(), std::cos(kPi / 6), 1e-15);
  EXPECT_NEAR(q.y(), std::sin(kPi / 6), 1e-15);
}

TEST(Rotation, EulerComposesInChannelOrder) {
  // ZXY with (90, 90, 0) degrees: R = Rz(90) Rx(90). Rx first moves Y to Z, then Rz keeps Z.
  EulerOrder zxy;
  ASSERT_TRUE(EulerOrder::parse("ZXY", &zxy));
  const Quat q = quat_from_euler(Vec3(kPi / 2, kPi / 2, 0), zxy);
  EXPECT_TRUE((q * Vec3::UnitY()).isApprox(Vec3::UnitZ(), 1e-12));
  // ... and X: Rx keeps X, Rz takes it to Y.
  EXPECT_TRUE((q * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
}

TEST(Rotation, EulerRoundTripsForEveryOrder) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> middle(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (const char* name : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    EulerOrder order;
    ASSERT_TRUE(EulerOrder::parse(name, &order));
    for (int i = 0; i < 2000; ++i) {
      const Vec3 angles(angle(rng), middle(rng), angle(rng));
      const Quat q = quat_from_euler(angles, order);
      const Vec3 back = euler_from_quat(q, order);
      EXPECT_TRUE(back.isApprox(angles, 1e-9))
          << name << ": " << angles.transpose() << " -> " << back.transpose();
      expect_same_rotation(quat_from_euler(back, order), q, 1e-12);
    }
  }
}

TEST(Rotation, EulerHandlesGimbalLock) {
  for (const char* name : {"XYZ", "ZXY", "ZYX"}) {
    EulerOrder order;
    ASSERT_TRUE(EulerOrder::parse(name, &order));
    for (const double middle : {kPi / 2, -kPi / 2}) {
      const Quat q = quat_from_euler(Vec3(0.3, middle, -0.4), order);
      const Vec3 back = euler_from_quat(q, order);
      EXPECT_TRUE(back.allFinite());
      expect_same_rotation(quat_from_euler(back, order), q, 1e-12);
    }
  }
}

TEST(Rotation, ForwardUpRoundTrip) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 500; ++i) {
    const Quat q = Quat(Eigen::AngleAxisd(3 * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized()));
    const ForwardUp fu = forward_up_from_quat(q);
    expect_same_rotation(quat_from_forward_up(fu.forward, fu.up), q, 1e-12);
    // Scaled and slightly non-orthogonal inputs still give the nearest rotation with that forward.
    const Quat r = quat_from_forward_up(2.5 * fu.forward, fu.up + 0.05 * fu.forward);
    EXPECT_TRUE((r * Vec3::UnitZ()).isApprox(fu.forward, 1e-12));
  }
}

TEST(Rotation, ForwardUpDegenerateInputNeverNaN) {
  EXPECT_TRUE(quat_from_forward_up(Vec3::Zero(), Vec3::Zero()).coeffs().allFinite());
  EXPECT_TRUE(quat_from_forward_up(Vec3::UnitY(), Vec3::UnitY()).coeffs().allFinite());
  const Quat q = quat_from_forward_up(Vec3::UnitX(), Vec3::UnitX());
  EXPECT_TRUE((q * Vec3::UnitZ()).isApprox(Vec3::UnitX(), 1e-12));
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
}

TEST(Rotation, HemisphereAndAngle) {
  const Quat a = quat_from_yaw(0.2);
  const Quat b(-a.coeffs());
  EXPECT_GT(quat_align_hemisphere(b, a).dot(a), 0.0);
  EXPECT_NEAR(quat_angle_between(a, b), 0.0, 1e-7);
  EXPECT_NEAR(quat_angle_between(quat_from_yaw(0.0), quat_from_yaw(0.5)), 0.5, 1e-12);
  EXPECT_NEAR(radians_to_degrees(degrees_to_radians(33.0)), 33.0, 1e-12);
}

}  // namespace
}  // namespace mib
