// Easing curves shared by the runtime's blends.
#ifndef MIB_CORE_EASING_H_
#define MIB_CORE_EASING_H_

#include <algorithm>

namespace mib {

// 3x^2 - 2x^3 of x clamped to [0, 1]: from 0 to 1 with no velocity at either end.
inline double smoothstep(double x) {
  const double t = std::clamp(x, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace mib

#endif  // MIB_CORE_EASING_H_
