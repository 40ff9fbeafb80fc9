#pragma once
//! The classifier's input (Sec. 4): ||F_t||, ||X_c - C_p|| and angle(d_c, d_d).

#include "sharc/path.hpp"
#include "sharc/types.hpp"

#include <array>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sharc {

//! Number of features the classifier reads.
inline constexpr std::size_t kNumFeatures = 3;
//! The classifier's inputs, by name, in the order of a model's input vector and of the dataset columns.
//! This is the one definition of that order: model files name their inputs (`feature_names`) and are
//! refused at load unless they list exactly these, so a model trained on another order is never fed
//! swapped inputs.
inline constexpr std::array<std::string_view, kNumFeatures> kFeatureNames{"force_norm", "angle", "distance"};

//! The inputs of a recogniser with the direction memory (IntentionEstimator; docs/LEARNING.md): the three
//! features, then the running mean of cos(angle) and sin(angle) weighted by the operator's impulse, which
//! keeps the direction of the last push through the low-force stretches where the angle itself is noise.
//! A model file names its inputs, and these lists (kFeatureNames, kMemoryInputNames, kRichInputNames)
//! are the only layouts the controller computes.
inline constexpr std::size_t kNumMemoryInputs = kNumFeatures + 2;
inline constexpr std::array<std::string_view, kNumMemoryInputs> kMemoryInputNames{
    "force_norm", "angle", "distance", "direction_memory_cos", "direction_memory_sin"};

//! The rich inputs: kMemoryInputNames, then what the controller knows online beyond the paper's three,
//! all from the force the admittance acts on and the COMMANDED motion (x_c, x_c'), never the measured
//! pose (a real arm lags the command by a few tenths of a second, and that lag must not read as intent):
//! - force_rate_along, force_rate_across [N/s]: the force vector's rate (below), its component along the
//!   path's direction (signed: a push turning against the plan reads negative before the angle flips) and
//!   the norm of the rest (a push swerving sideways). A change of intention is a change of force.
//! - velocity_along, velocity_across [m/s]: the commanded velocity x_c' along the path (signed) and across
//!   it: where the robot is actually being taken, guidance and operator together.
//! - push_age [s]: time since ||F_t|| was last at least kRichPushForce, at most kRichPushAgeCap: a rest
//!   right after a push is still that push's intention; a long one is not.
//! The rate is (F - F_lp) / kRichForceRateTime, F_lp the force low-passed with that time constant,
//! integrated exactly for a force linear between samples: a ramp's slope reads the same at the
//! controller's 1 kHz and the recordings' 100 Hz. The angle and distance rates are left out: the angle is
//! noise at low force (docs/LEARNING.md), and the distance's rate is the across velocity seen from the
//! path.
inline constexpr std::size_t kNumRichInputs = kNumMemoryInputs + 5;
inline constexpr std::array<std::string_view, kNumRichInputs> kRichInputNames{
    "force_norm",       "angle",         "distance",       "direction_memory_cos", "direction_memory_sin",
    "force_rate_along", "force_rate_across", "velocity_along", "velocity_across",     "push_age"};
inline constexpr double kRichForceRateTime = 0.05;  //!< [s]
inline constexpr double kRichPushForce = 3.0;       //!< [N]: above it the angle separates the classes
inline constexpr double kRichPushAgeCap = 2.0;      //!< [s]: an intention lasts seconds
//! Most inputs a model reads.
inline constexpr std::size_t kMaxModelInputs = kNumRichInputs;

//! The input layouts the controller computes, by the model's feature_names.
enum class InputLayout : std::uint8_t {
  Paper,   //!< kFeatureNames
  Memory,  //!< kMemoryInputNames
  Rich,    //!< kRichInputNames
};
//! The layout `names` is, if any: false for any other list (another order included).
[[nodiscard]] bool known_input_layout(const std::vector<std::string>& names, InputLayout& layout) noexcept;
//! True if `names` is one of the layouts; `memory`: it reads the direction memory (Memory or Rich).
[[nodiscard]] bool known_model_inputs(const std::vector<std::string>& names, bool& memory) noexcept;
//! Inputs of `layout`.
[[nodiscard]] constexpr std::size_t num_inputs(InputLayout layout) noexcept {
  return layout == InputLayout::Rich ? kNumRichInputs : layout == InputLayout::Memory ? kNumMemoryInputs : kNumFeatures;
}

//! Angle reported when a direction is undefined: the operator force is zero (inside the deadband) or
//! the planned path has no length. pi/2 is the one value that says neither "with" (0) nor "against"
//! (pi) the plan; with a zero force the classifier is then left to the force feature.
inline constexpr double kUndefinedAngle = std::numbers::pi / 2.0;

//! The features of one path, in kFeatureNames order.
struct Features {
  double force_norm = 0.0;        //!< ||F_t|| [N]
  double angle = kUndefinedAngle; //!< angle between the operator force and the planned direction [rad]
  double distance = 0.0;          //!< ||X_c - C_p|| [m]
};

//! Writes `f` as a model's input vector (kNumFeatures values, kFeatureNames order).
inline void write_model_input(const Features& f, double* input) noexcept {
  input[0] = f.force_norm;
  input[1] = f.angle;
  input[2] = f.distance;
}

//! "force_norm, angle, distance", for messages; with `memory`, the kMemoryInputNames.
[[nodiscard]] std::string feature_list(bool memory = false);
//! The names of `layout`, comma-separated, for messages.
[[nodiscard]] std::string feature_list(InputLayout layout);

//! The rich inputs' history: the operator's force, low-passed for its rate, and the time since its last
//! push. One per controller (the force is the operator's, not a path's); restarted with a stream.
struct ForceHistory {
  Vec3 force_previous{Vec3::Zero()};  //!< F_t of the previous step [N]
  Vec3 force_lowpass{Vec3::Zero()};   //!< F_lp [N]
  Vec3 force_rate{Vec3::Zero()};      //!< (F - F_lp) / kRichForceRateTime [N/s]
  double push_age = kRichPushAgeCap;  //!< [s]
  bool started = false;               //!< false: the next step starts it (rate 0)
};
//! One step of `history` with this cycle's operator force `force_base` [N] after `dt` [s]. noexcept,
//! allocation-free; a non-finite force or step leaves it as it was.
void advance_force_history(double dt, const Vec3& force_base, ForceHistory& history) noexcept;

//! What the rich inputs read this cycle besides a path's features (base frame).
struct RichCycle {
  Vec3 force_rate{Vec3::Zero()};        //!< ForceHistory::force_rate [N/s]
  Vec3 velocity_command{Vec3::Zero()};  //!< x_c' [m/s]
  double push_age = kRichPushAgeCap;    //!< ForceHistory::push_age [s]
};
//! The five inputs after the memory (kRichInputNames order) against a path of direction `path_direction`
//! (start -> goal, any length; zero: no direction, the along parts are 0), into out[0..4].
void write_rich_inputs(const RichCycle& cycle, const Vec3& path_direction, double* out) noexcept;

//! Computes the features of operator force `force_base` at compliant position `x_c` against the
//! planned segment. d_d is the segment's direction (start -> end) and d_c the direction of the
//! operator force, the motion the operator induces through the admittance;
//! angle = atan2(|d_d x d_c|, d_d . d_c) in [0, pi].
[[nodiscard]] Features compute_features(const Vec3& force_base, const Vec3& x_c,
                                        const Segment& path) noexcept;

//! compute_features() against the segments start -> ends[i] (Sec. 6: every virtual path starts where
//! the decision started), into out[i], for min(ends.size(), out.size()) segments. One segment per
//! vector lane, with a vectorised atan2; equal to compute_features() within a few ulp. `simd_width`: 0
//! for the widest vectors this CPU runs, 2, 4 or 8 to cap them (for comparisons).
void compute_features_batch(const Vec3& force_base, const Vec3& x_c, const Vec3& start, std::span<const Vec3> ends,
                            std::span<Features> out, int simd_width = 0) noexcept;

}  // namespace sharc
