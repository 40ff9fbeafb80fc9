#include "sharc/features.hpp"

#include <cmath>

namespace sharc {

Features compute_features(const Vec3& force_base, const Vec3& x_c, const Segment& path) noexcept {
  Features f;
  f.force_norm = force_base.norm();
  f.distance = closest_point(path, x_c).distance;
  const Vec3 d_d = path.end - path.start;
  if (f.force_norm > 0.0 && d_d.squaredNorm() > 1e-18) {
    f.angle = std::atan2(d_d.cross(force_base).norm(), d_d.dot(force_base));
  } else {
    f.angle = kUndefinedAngle;
  }
  return f;
}

}  // namespace sharc
