#pragma once
// Registration of the suite in a fixed order: each reference is registered (and so runs) before the
// benchmark compared with it, so the ratio reporter in main.cpp has its time at hand.
#include <string>
#include <vector>

namespace sharc::bench {

struct ReferencePair {
  std::string ours;       // benchmark name without arguments
  std::string reference;  // the benchmark it is compared with, same arguments
  std::string counter;    // counter added to `ours`: reference time / our time
};

inline const std::vector<ReferencePair>& reference_pairs() {
  static const std::vector<ReferencePair> pairs{
      {"BM_MlpInference", "BM_OpenCvAnnPredict", "opencv_time_ratio"},
      {"BM_Train", "BM_OpenCvTrain", "opencv_time_ratio"},
      {"BM_TrainFast", "BM_OpenCvTrain", "opencv_time_ratio"},
  };
  return pairs;
}

// Defined by the bench_*.cpp files; each registers nothing when what it measures is not built.
void register_inference();
void register_controller();
void register_training();
void register_closed_loop();
void register_replay();
void register_recording();

inline void register_all() {
  register_inference();
  register_controller();
  register_training();
  register_closed_loop();
  register_replay();
  register_recording();
}

}  // namespace sharc::bench
