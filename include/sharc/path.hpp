#pragma once
//! Path geometry: the planned motion is a linear segment (Sec. 4).

#include "sharc/types.hpp"

namespace sharc {

struct Segment {
  Vec3 start{Vec3::Zero()};
  Vec3 end{Vec3::Zero()};
  [[nodiscard]] double length() const noexcept { return (end - start).norm(); }
};

struct ClosestPoint {
  Vec3 point{Vec3::Zero()};  //!< C_p, the closest point of the segment [m]
  double progress = 0.0;     //!< position of C_p along the segment, 0 at start, 1 at end
  double distance = 0.0;     //!< ||p - C_p|| [m]
};

//! Closest point of `segment` to `p`. A degenerate segment (length 0) has its start as closest point.
[[nodiscard]] ClosestPoint closest_point(const Segment& segment, const Vec3& p) noexcept;

}  // namespace sharc
