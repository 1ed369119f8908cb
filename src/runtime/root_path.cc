#include "mib/runtime/root_path.h"

#include <algorithm>
#include <cmath>

namespace mib {
namespace {

Vec3 ground(const Vec3& v) { return Vec3(v.x(), 0.0, v.z()); }

}  // namespace

CatmullRomPath::CatmullRomPath(std::vector<RootPathPoint> points) : points_(std::move(points)) {
  all_facings_ = std::all_of(points_.begin(), points_.end(),
                             [](const RootPathPoint& p) { return p.facing.has_value(); });
  for (RootPathPoint& p : points_) p.position = ground(p.position);
}

int CatmullRomPath::segment(double time) const {
  const int n = static_cast<int>(points_.size());
  int i = 0;
  while (i + 2 < n && time >= points_[static_cast<size_t>(i + 1)].time) ++i;
  return i;
}

// Cubic Hermite on [t1, t2] with Catmull-Rom tangents from the neighbours' times (non-uniform).
Vec3 CatmullRomPath::position(double time) const {
  const size_t n = points_.size();
  if (time <= points_.front().time) return points_.front().position;
  if (time >= points_.back().time) return points_.back().position;
  const size_t i = static_cast<size_t>(segment(time));
  const RootPathPoint& p1 = points_[i];
  const RootPathPoint& p2 = points_[i + 1];
  const double h = p2.time - p1.time;
  auto tangent = [&](size_t k) -> Vec3 {
    const size_t a = k == 0 ? 0 : k - 1;
    const size_t b = std::min(k + 1, n - 1);
    const double dt = points_[b].time - points_[a].time;
    return dt > 0.0 ? Vec3((points_[b].position - points_[a].position) / dt) : Vec3::Zero();
  };
  const Vec3 m1 = tangent(i) * h;
  const Vec3 m2 = tangent(i + 1) * h;
  const double s = (time - p1.time) / h;
  const double s2 = s * s;
  const double s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p1.position + (s3 - 2 * s2 + s) * m1 +
         (-2 * s3 + 3 * s2) * p2.position + (s3 - s2) * m2;
}

Vec3 CatmullRomPath::velocity(double time) const {
  constexpr double kDt = 1.0 / 120.0;
  return (position(time) - position(time - kDt)) / kDt;
}

Vec3 CatmullRomPath::direction(double time) const {
  if (all_facings_) {
    const double t = std::clamp(time, points_.front().time, points_.back().time);
    const size_t i = static_cast<size_t>(segment(t));
    const double a = *points_[i].facing;
    const double b = *points_[i + 1].facing;
    const double s = (t - points_[i].time) / (points_[i + 1].time - points_[i].time);
    const double d = std::remainder(b - a, 2.0 * 3.141592653589793);
    const double yaw = a + std::clamp(s, 0.0, 1.0) * d;
    return Vec3(std::sin(yaw), 0.0, std::cos(yaw));
  }
  // The tangent, searched backwards through stops (and forwards at the very start).
  constexpr double kLook = 1.0 / 30.0;
  for (int k = 0; k < 600; ++k) {
    const double t = std::min(time, points_.back().time) - k * kLook;
    const Vec3 d = position(t + kLook) - position(t);
    if (d.norm() > 1e-5) return d.normalized();
    if (t < points_.front().time) break;
  }
  for (int k = 1; k < 600; ++k) {
    const Vec3 d = position(points_.front().time + (k + 1) * kLook) -
                   position(points_.front().time + k * kLook);
    if (d.norm() > 1e-5) return d.normalized();
  }
  return Vec3::UnitZ();
}

}  // namespace mib
