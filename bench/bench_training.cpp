// Training to convergence on the same 10 000-row synthetic dataset (8 000 training rows, 2 000 held-out
// test rows): sharc::learn::train_mlp against OpenCV's ANN_MLP (RPROP), both 3-25-4, each reporting
// its test accuracy, so a speed-up is only worth something at equal or better accuracy.
#include "bench_common.hpp"
#include "bench_registry.hpp"
#include "opencv_ann.hpp"

// The trainer is part of the tool layers (SHARC_BUILD_TOOLS); a core-only build has no BM_Train.
#ifdef SHARC_BENCH_HAVE_TOOLS
#include "learn/trainer.hpp"
#endif

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <string>
#include <utility>

namespace sharc::bench {
namespace {

const Split& data() {
  static const Split s = make_split(10000, 2018);
  return s;
}

#ifdef SHARC_BENCH_HAVE_OPENCV
// Trained until OpenCV's own default rule says it has converged (1000 iterations or a relative error
// change below 0.01). Tightening the tolerance buys no accuracy on this data (0.92 at 50, 400 and 1000
// iterations) but many times the time; docs/PERFORMANCE.md lists the sweep.
void BM_OpenCvTrain(benchmark::State& state) {
  const opencv::TrainSettings settings{};
  double acc = 0.0;
  for (auto _ : state) {
    auto ann = opencv::train(data().train, settings);
    state.PauseTiming();
    acc = opencv::accuracy(ann, data().test);
    state.ResumeTiming();
  }
  state.counters["test_accuracy"] = acc;
  state.SetLabel("RPROP, OpenCV's default stopping rule");
}
#endif

#ifdef SHARC_BENCH_HAVE_TOOLS
learn::Dataset to_learn(const Dataset& d) {
  learn::Dataset out;
  out.file = "synthetic";
  out.x.resize(static_cast<Eigen::Index>(d.size()), 3);
  for (std::size_t i = 0; i < d.size(); ++i)
    for (int c = 0; c < 3; ++c) out.x(static_cast<Eigen::Index>(i), c) = d.row(i)[c];
  out.y = d.y;
  out.class_names = class_names();
  return out;
}

double accuracy(const MlpModel& model, const Dataset& d) {
  MlpClassifier classifier(model);
  MlpWorkspace classifier_ws = classifier.workspace();
  std::array<double, kMaxClasses> p{};
  std::size_t correct = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    classifier.classify(d.row(i), p.data(), classifier_ws);
    correct += std::max_element(p.begin(), p.begin() + 4) - p.begin() == d.y[i];
  }
  return static_cast<double>(correct) / static_cast<double>(d.size());
}

// `fast`: large batches and a high step size, early stopping after 3 epochs without improvement: the
// same network and the same accuracy as OpenCV's in a fraction of the epochs. Otherwise the trainer's
// defaults, which are what `sharc train` uses.
void train_benchmark(benchmark::State& state, bool fast) {
  const learn::Dataset train = to_learn(data().train);
  learn::TrainOptions options;
  if (fast) {
    options.batch_size = 512;
    options.learning_rate = 3e-2;
    options.max_epochs = 15;
    options.patience = 3;
  }
  double acc = 0.0;
  int epochs = 0;
  for (auto _ : state) {
    const auto result = learn::train_mlp(train, options);
    state.PauseTiming();
    acc = accuracy(result.model, data().test);
    epochs = result.epochs_run;
    state.ResumeTiming();
  }
  state.counters["test_accuracy"] = acc;
  state.counters["epochs"] = epochs;
  state.SetLabel(fast ? "Adam, batch 512, lr 0.03, patience 3" : "Adam, trainer defaults (sharc train)");
}
void BM_Train(benchmark::State& state) { train_benchmark(state, false); }
void BM_TrainFast(benchmark::State& state) { train_benchmark(state, true); }
#endif

}  // namespace

void register_training() {
#ifdef SHARC_BENCH_HAVE_OPENCV
  benchmark::RegisterBenchmark("BM_OpenCvTrain", BM_OpenCvTrain)
      ->Unit(benchmark::kMillisecond)
      ->MeasureProcessCPUTime()  // OpenCV may train on several threads
      ->UseRealTime()
      ->Iterations(1);
#endif
#ifdef SHARC_BENCH_HAVE_TOOLS
  using Fn = void (*)(benchmark::State&);
  for (const auto& [name, fn] : {std::pair<const char*, Fn>{"BM_Train", BM_Train}, {"BM_TrainFast", BM_TrainFast}})
    benchmark::RegisterBenchmark(name, fn)
        ->Unit(benchmark::kMillisecond)
        ->MeasureProcessCPUTime()
        ->UseRealTime()
        ->Iterations(1);
#endif
}

}  // namespace sharc::bench
