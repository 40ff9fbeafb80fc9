#include "sharc/path.hpp"

#include <algorithm>

namespace sharc {

ClosestPoint closest_point(const Segment& segment, const Vec3& p) noexcept {
  const Vec3 d = segment.end - segment.start;
  const double len2 = d.squaredNorm();
  ClosestPoint c;
  c.progress = len2 > 1e-18 ? std::clamp((p - segment.start).dot(d) / len2, 0.0, 1.0) : 0.0;
  c.point = segment.start + c.progress * d;
  c.distance = (p - c.point).norm();
  return c;
}

}  // namespace sharc
