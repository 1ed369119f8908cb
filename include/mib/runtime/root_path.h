// A root path for trajectory control: ground points with times, joined by a Catmull-Rom spline
// (centripetal parameterisation is not needed: the times parameterise it). Before the first and
// after the last point the path holds still at its end points.
//
// The facing at a time is the point's own facing where every point has one (interpolated by
// the shortest angle), else the direction of travel (the spline's tangent), held through stops.
#ifndef MIB_RUNTIME_ROOT_PATH_H_
#define MIB_RUNTIME_ROOT_PATH_H_

#include <optional>
#include <vector>

#include "mib/runtime/controller.h"

namespace mib {

struct RootPathPoint {
  double time = 0.0;             // seconds, increasing
  Vec3 position = Vec3::Zero();  // y ignored
  std::optional<double> facing;  // yaw in radians (0 = +Z), optional
};

class CatmullRomPath {
 public:
  // At least two points with increasing times.
  explicit CatmullRomPath(std::vector<RootPathPoint> points);

  Vec3 position(double time) const;
  Vec3 velocity(double time) const;  // metres per second
  Vec3 direction(double time) const;
  PathPoint at(double time) const { return {position(time), direction(time), velocity(time)}; }

 private:
  int segment(double time) const;

  std::vector<RootPathPoint> points_;
  bool all_facings_ = false;
};

}  // namespace mib

#endif  // MIB_RUNTIME_ROOT_PATH_H_
