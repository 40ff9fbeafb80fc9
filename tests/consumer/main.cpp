// Uses the installed core: one second of hand guiding with 10 N must move the robot forward.
#include <sharc/controller.hpp>

int main() {
  sharc::ControllerConfig config;
  config.safety.release_time = 0.0;
  sharc::Controller controller(config);
  sharc::Input in;
  in.pose_measured.position = {0.5, 0.0, 0.5};
  sharc::Output out;
  for (int i = 0; i < 1000; ++i) {
    in.wrench_sensor.force = {10.0, 0.0, 0.0};
    controller.update(in, out);
  }
  return out.pose_command.position.x() > 0.51 ? 0 : 1;
}
