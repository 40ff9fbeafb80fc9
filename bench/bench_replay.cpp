// `sharc replay` without its file I/O: the controller over a whole recorded stream held in memory, as
// the CLI runs it (io::replay, the per-step table formatted into a discarding stream) and as the Python
// binding runs it (io::replay_into, every output written into arrays). One iteration is one whole
// stream; scripts/bench_python_replay.py times Controller.replay on the same stream against these.
// The stream: the CSV named by SHARC_BENCH_STREAM, else data/sample_stream.csv played forward and back
// to 10^6 rows (continuous positions).
#include "bench_config.hpp"
#include "bench_registry.hpp"

#ifdef SHARC_BENCH_HAVE_TOOLS
#include "io/replay.hpp"
#endif

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <algorithm>
#include <memory>
#include <optional>
#include <streambuf>
#include <vector>

namespace sharc::bench {

#ifdef SHARC_BENCH_HAVE_TOOLS
namespace {

constexpr std::size_t kDefaultRows = 1000000;

const io::CsvTable& bench_stream() {
  static const io::CsvTable table = [] {
    if (const char* path = std::getenv("SHARC_BENCH_STREAM"); path != nullptr && *path != '\0') {
      io::CsvTable t = io::read_csv(path, io::stream_schema());
      io::validate_stream(t);
      return t;
    }
    const io::CsvTable sample =
        io::read_csv(std::filesystem::path(SHARC_SOURCE_DIR) / "data/sample_stream.csv", io::stream_schema());
    const int tc = sample.column("t");
    const std::size_t n = sample.rows.size();
    const double dt = sample.rows[1][static_cast<std::size_t>(tc)] - sample.rows[0][static_cast<std::size_t>(tc)];
    io::CsvTable t = sample;
    t.rows.clear();
    t.line_of_row.clear();
    for (std::size_t i = 0; i < kDefaultRows; ++i) {
      const std::size_t lap = i / n, k = i % n;
      auto row = sample.rows[lap % 2 == 0 ? k : n - 1 - k];
      row[static_cast<std::size_t>(tc)] = static_cast<double>(i) * dt;
      t.rows.push_back(std::move(row));
      t.line_of_row.push_back(0);
    }
    return t;
  }();
  return table;
}

// A stream that formats and throws the text away: the CLI's work without the file.
class NullBuffer final : public std::streambuf {
 protected:
  int_type overflow(int_type c) override { return c; }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

void report(benchmark::State& state, std::size_t rows, const io::ReplaySummary& s) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * rows));
  state.counters["rows"] = static_cast<double>(rows);
  state.counters["ok_fraction"] = 1.0 - static_cast<double>(s.rows_not_ok) / static_cast<double>(rows);
}

void BM_ReplayCsv(benchmark::State& state) {
  const io::CsvTable& table = bench_stream();
  const BenchModel model = default_model();
  NullBuffer buffer;
  std::ostream out(&buffer);
  io::ReplaySummary s;
  for (auto _ : state) {
    Controller controller(default_config(), model.model);
    s = io::replay(controller, table, out, io::PoseSource::Command);
  }
  report(state, table.rows.size(), s);
  state.SetLabel(model.source);
}


// Arg 0: the outputs in buffers reused from replay to replay; 1: in fresh memory each replay (the
// Python binding's case: new numpy arrays every call).
void BM_ReplayArrays(benchmark::State& state) {
  const bool fresh = state.range(0) == 1;
  const io::CsvTable& table = bench_stream();
  const io::StreamColumns columns = io::stream_columns(table);
  const BenchModel model = default_model();
  const std::size_t n = table.rows.size(), c = model.model.num_classes();
  const std::size_t k = default_config().targets.candidates.size();
  std::optional<io::ReplayBuffers> reused;
  if (!fresh) reused.emplace(n, c, k, true);
  io::ReplaySummary s;
  for (auto _ : state) {
    std::optional<io::ReplayBuffers> buffers;
    if (fresh) buffers.emplace(n, c, k, false);
    const io::ReplayColumns& o = fresh ? buffers->columns : reused->columns;
    Controller controller(default_config(), model.model);
    s = io::replay_into(controller, columns.view, io::PoseSource::Command, o);
    benchmark::DoNotOptimize(o.position[3 * (n - 1)]);
  }
  report(state, n, s);
  state.SetLabel(model.source);
}

}  // namespace

void register_replay() {
  benchmark::RegisterBenchmark("BM_ReplayCsv", BM_ReplayCsv)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("BM_ReplayArrays", BM_ReplayArrays)
      ->ArgName("fresh")
      ->Arg(0)
      ->Arg(1)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}
#else
void register_replay() {}
#endif

}  // namespace sharc::bench
