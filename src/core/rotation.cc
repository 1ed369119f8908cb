#include "mib/core/rotation.h"

#include <cctype>
#include <cmath>

namespace mib {

bool EulerOrder::parse(std::string_view text, EulerOrder* out) {
  if (text.size() != 3) return false;
  EulerOrder order;
  bool seen[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(text[i])));
    if (c < 'X' || c > 'Z') return false;
    const int axis = c - 'X';
    if (seen[axis]) return false;
    seen[axis] = true;
    order.axes[i] = axis;
  }
  *out = order;
  return true;
}

std::string EulerOrder::name() const {
  std::string result;
  for (const int axis : axes) result.push_back(static_cast<char>('X' + axis));
  return result;
}

Quat quat_from_axis_angle(int axis, double angle) {
  const double half = 0.5 * angle;
  const double s = std::sin(half);
  Quat q(std::cos(half), 0.0, 0.0, 0.0);
  q.coeffs()[axis] = s;  // coeffs() is (x, y, z, w)
  return q;
}

Quat quat_from_euler(const Vec3& angles, const EulerOrder& order) {
  return quat_from_axis_angle(order.axes[0], angles[0]) *
         quat_from_axis_angle(order.axes[1], angles[1]) *
         quat_from_axis_angle(order.axes[2], angles[2]);
}

Vec3 euler_from_quat(const Quat& q, const EulerOrder& order) {
  // For R = R_i(a) R_j(b) R_k(c) with sign s = +1 when (i, j, k) is a cyclic order of (X, Y, Z):
  //   R[i][k] = s sin b,  R[j][k] = -s sin a cos b,  R[k][k] = cos a cos b,
  //   R[i][j] = -s cos b sin c,  R[i][i] = cos b cos c.
  // atan2 with hypot keeps full precision near the poles, where asin would not.
  const Mat3 r = q.normalized().toRotationMatrix();
  const int i = order.axes[0];
  const int j = order.axes[1];
  const int k = order.axes[2];
  const double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
  const double cos_b = std::hypot(r(i, i), r(i, j));
  const double b = std::atan2(s * r(i, k), cos_b);
  double a;
  double c;
  if (cos_b > 1e-12) {
    a = std::atan2(-s * r(j, k), r(k, k));
    c = std::atan2(-s * r(i, j), r(i, i));
  } else {
    // Gimbal lock: only a + c (or a - c) is defined; give it all to the first angle.
    a = std::atan2(s * r(k, j), r(j, j));
    c = 0.0;
  }
  return Vec3(a, b, c);
}

ForwardUp forward_up_from_quat(const Quat& q) {
  return ForwardUp{q * Vec3::UnitZ(), q * Vec3::UnitY()};
}

Quat quat_from_forward_up(const Vec3& forward, const Vec3& up) {
  constexpr double kTiny = 1e-12;
  Vec3 z = forward;
  if (!(z.squaredNorm() > kTiny)) z = Vec3::UnitZ();  // also catches NaN
  z.normalize();
  Vec3 x = up.cross(z);
  if (!(x.squaredNorm() > kTiny)) {
    // Up is zero or parallel to forward: use the world axis least aligned with forward.
    const Vec3 fallback = std::abs(z.y()) < 0.9 ? Vec3::UnitY() : Vec3::UnitX();
    x = fallback.cross(z);
  }
  x.normalize();
  const Vec3 y = z.cross(x);
  Mat3 m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return Quat(m).normalized();
}

Quat quat_align_hemisphere(const Quat& q, const Quat& reference) {
  return q.dot(reference) < 0.0 ? Quat(-q.coeffs()) : q;
}

double quat_angle_between(const Quat& a, const Quat& b) {
  const double d = std::min(1.0, std::abs(a.normalized().dot(b.normalized())));
  return 2.0 * std::acos(d);
}

Quat quat_from_yaw(double angle) { return quat_from_axis_angle(1, angle); }

}  // namespace mib
