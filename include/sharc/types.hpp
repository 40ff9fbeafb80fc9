#pragma once
//! Basic geometric types shared by every stage of the controller. All quantities are SI and, unless a
//! name says otherwise, expressed in the robot base frame.

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>

namespace sharc {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

//! Largest number of intention classes a model may have (fixed so the cycle never allocates).
inline constexpr std::size_t kMaxClasses = 8;

//! Class posteriors of one classification, the first `num_classes` entries are valid.
using Posteriors = std::array<double, kMaxClasses>;

//! A rigid pose: position [m] and orientation (unit quaternion), base frame.
struct Pose {
  Vec3 position{Vec3::Zero()};
  Quat orientation{Quat::Identity()};
};

//! Linear [m/s] and angular [rad/s] velocity, base frame.
struct Twist {
  Vec3 linear{Vec3::Zero()};
  Vec3 angular{Vec3::Zero()};
};

//! Force [N] and torque [N m]. The frame is part of the variable's name where it is used.
struct Wrench {
  Vec3 force{Vec3::Zero()};
  Vec3 torque{Vec3::Zero()};
};

//! True when every coefficient is finite (no NaN, no infinity).
template <typename Derived>
[[nodiscard]] inline bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  return m.allFinite();
}
[[nodiscard]] inline bool all_finite(const Quat& q) noexcept { return q.coeffs().allFinite(); }
[[nodiscard]] inline bool all_finite(const Pose& p) noexcept {
  return p.position.allFinite() && p.orientation.coeffs().allFinite();
}
[[nodiscard]] inline bool all_finite(const Wrench& w) noexcept {
  return w.force.allFinite() && w.torque.allFinite();
}

}  // namespace sharc
