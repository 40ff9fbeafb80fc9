// Example 1: the controller in free motion. The operator pushes the handle with a constant 10 N along
// x for one second, then lets go; with M = 10 kg and D = 255 N s/m the hand-guided speed settles at
// F / D = 0.039 m/s and the robot coasts to rest after release.
#include <sharc/controller.hpp>

#include <cstdio>

int main() {
  sharc::ControllerConfig config;
  config.safety.release_time = 0.0;
  sharc::Controller controller(config);  // no model: pure admittance with the safety envelope

  sharc::Input in;
  in.pose_measured.position = {0.5, 0.0, 0.5};
  sharc::Output out;
  for (int i = 0; i < 2000; ++i) {
    in.wrench_sensor.force = {i >= 10 && i < 1000 ? 10.0 : 0.0, 0.0, 0.0};
    controller.update(in, out);
    in.pose_measured = out.pose_command;  // an ideal robot follows the command
    if (i % 250 == 0)
      std::printf("t=%.3f s  x=%.4f m  vx=%.4f m/s  status=%s\n", i * in.dt, out.pose_command.position.x(),
                  out.twist_command.linear.x(), std::string(sharc::to_string(out.status)).c_str());
  }
  return out.status == sharc::Status::Ok ? 0 : 1;
}
