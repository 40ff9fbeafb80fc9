#pragma once
// A hand-built classifier for tests: one linear layer (multinomial logistic regression) over
// (force_norm [N], angle [rad], distance [m]) whose decisions can be worked out by hand:
//   accompany:            20 - 10 f          (wins when the force is below ~1-2 N)
//   opposite:             10 a - 20          (wins when the angle is large, a > ~2.3 rad at d = 0)
//   coinciding:           10 - 5 a - 200 d   (wins for small angle and distance)
//   coinciding_deviation: 200 d - 5          (wins once the distance exceeds ~0.04 m)
#include <sharc/mlp.hpp>

namespace sharc::test {

inline MlpModel rule_model() {
  MlpModel m;
  DenseLayer out;
  out.weights.resize(4, 3);
  out.weights << -10, 0, 0,   //
      0, 10, 0,               //
      0, -5, -200,            //
      0, 0, 200;
  out.bias.resize(4);
  out.bias << 20, -20, 10, -5;
  out.activation = Activation::Linear;
  m.layers.push_back(out);
  m.input_mean = Eigen::Vector3d::Zero();
  m.input_std = Eigen::Vector3d::Ones();
  m.class_names = {"accompany", "opposite", "coinciding", "coinciding_deviation"};
  m.feature_names = {"force_norm", "angle", "distance"};
  return m;
}

}  // namespace sharc::test

namespace sharc::test {

//! A hand-built model that reads the direction memory (version 2 inputs): one linear layer over
//! (force_norm, angle, distance, direction_memory_cos, direction_memory_sin) whose logits are
//! opposite = -10 m_cos and coinciding = 10 m_cos, so the class is the sign of the remembered cos(angle).
inline MlpModel memory_model(double impulse = 2.0, double hold_time = 0.0) {
  MlpModel m;
  DenseLayer out;
  out.weights.resize(2, 5);
  out.weights << 0, 0, 0, -10, 0,  //
      0, 0, 0, 10, 0;
  out.bias = Eigen::Vector2d::Zero();
  out.activation = Activation::Linear;
  m.layers.push_back(out);
  m.input_mean = Eigen::VectorXd::Zero(5);
  m.input_std = Eigen::VectorXd::Ones(5);
  m.class_names = {"opposite", "coinciding"};
  m.feature_names = {"force_norm", "angle", "distance", "direction_memory_cos", "direction_memory_sin"};
  m.memory = DirectionMemoryConfig{impulse, hold_time};
  return m;
}

}  // namespace sharc::test

namespace sharc::test {

//! A hand-built model on the rich inputs (kRichInputNames): one linear layer whose logits are
//! opposite = -10 velocity_along and coinciding = 10 velocity_along, so the class is the sign of the
//! commanded velocity along the path.
inline MlpModel rich_model(double impulse = 2.0, double hold_time = 0.2) {
  MlpModel m;
  DenseLayer out;
  out.weights = Eigen::MatrixXd::Zero(2, 10);
  out.weights(0, 7) = -10.0;
  out.weights(1, 7) = 10.0;
  out.bias = Eigen::Vector2d::Zero();
  out.activation = Activation::Linear;
  m.layers.push_back(out);
  m.input_mean = Eigen::VectorXd::Zero(10);
  m.input_std = Eigen::VectorXd::Ones(10);
  m.class_names = {"opposite", "coinciding"};
  m.feature_names = {"force_norm",       "angle",             "distance",       "direction_memory_cos",
                     "direction_memory_sin", "force_rate_along", "force_rate_across", "velocity_along",
                     "velocity_across",  "push_age"};
  m.memory = DirectionMemoryConfig{impulse, hold_time};
  return m;
}

}  // namespace sharc::test
