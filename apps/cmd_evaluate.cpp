//! `sharc evaluate`: a model against a labelled dataset, streamed in file order through the controller's
//! own intention code (learn/stream.hpp): per sample, through the posterior filter, calibration, decision
//! latency and mode switches; with --splice also on the spliced stream (chunks of MIN-MAX seconds of each
//! class, shuffled), the figure that says how the recogniser copes with changes of intention. The
//! confusion matrices are printed like the paper's Table 2: row-normalised percentages, rows = true class.
#include "commands.hpp"
#include "common.hpp"
#include "learn_cli.hpp"

#include "io/error.hpp"
#include "io/recording.hpp"
#include "learn/dataset.hpp"
#include "learn/metrics.hpp"
#include "learn/stream.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>

namespace sharc::cli {

namespace {

struct EvaluateCommand {
  std::string model_path, data, config, splice, features;
  double dt = 0.0;
  std::uint64_t splice_seed = 1;
  bool json = false;

  int run() {
    const auto doc = io::load_yaml(or_default(config, "config/default.yaml"));
    const ControllerConfig cfg = io::controller_config(doc);
    const io::ModelFile mf = io::load_model(model_path);
    const learn::Dataset d = learn::read_dataset(data, &mf.model.class_names);
    // --features, when given, is checked against what the model file says it reads.
    if (!features.empty() && parse_features(features) != (learn::input_layout(mf.model) == InputLayout::Rich))
      throw io::InputError("--features", 0, 0, "'" + features + "', but " + model_path + " reads [" +
                                                   feature_list(learn::input_layout(mf.model)) + "]");
    learn::StreamOptions so;
    so.intention = cfg.intention;
    so.default_dt = dt;
    so.max_gap = cfg.safety.max_dt;
    std::optional<learn::SpliceOptions> sp;
    if (!splice.empty()) sp = parse_splice(splice, splice_seed);
    require_time_base(d, dt);
    const learn::StreamReport block = learn::evaluate_stream(mf.model, d, so);
    std::optional<learn::StreamReport> spliced;
    if (sp) spliced = learn::evaluate_stream(mf.model, learn::splice(d, *sp, so), so);

    if (json) {
      nlohmann::json j = block.to_json();
      j["model"] = model_path;
      j["data"] = data;
      j["labels"] = block.per_sample.labels();
      j["posterior_time_constant"] = so.intention.posterior_time_constant;
      j["dt"] = d.has_time() ? nlohmann::json("t column") : nlohmann::json(dt);
      if (spliced) {
        j["spliced"] = spliced->to_json();
        j["spliced"]["chunk_seconds"] = {sp->min_s, sp->max_s};
        j["spliced"]["seed"] = sp->seed;
        j["spliced_streamed_accuracy"] = spliced->streamed.accuracy();
      }
      std::cout << j.dump(1) << "\n";
      return 0;
    }
    std::printf("model %s on %s: %zu samples, dt %s, posterior filter time constant %.3f s\n\n", model_path.c_str(),
                data.c_str(), d.size(), d.has_time() ? "from the t column" : (std::to_string(dt) + " s").c_str(),
                so.intention.posterior_time_constant);
    // A recording's changes of class are the operator's own (marked within steps, and from step to
    // step): streamed as recorded, it is a spliced evaluation without artificial joins.
    if (io::is_recording(data)) {
      char title[160];
      std::snprintf(title, sizeof title, "streamed as recorded (%zu changes of class: the steps' and the operator's own)",
                    block.latencies.size());
      print_stream_report(title, block, true);
    } else {
      print_stream_report("streamed in file order (block order)", block, true);
    }
    if (spliced) {
      char title[160];
      std::snprintf(title, sizeof title, "\nstreamed spliced (chunks of %g-%g s per class, shuffled, seed %llu)",
                    sp->min_s, sp->max_s, static_cast<unsigned long long>(sp->seed));
      print_stream_report(title, *spliced, false);
    }
    return 0;
  }
};

void add_evaluate(CLI::App& app, Run& run) {
  auto opt = std::make_shared<EvaluateCommand>();
  CLI::App* cmd = app.add_subcommand("evaluate", "confusion matrix and accuracy of a model on a labelled dataset");
  cmd->add_option("--model", opt->model_path, "model JSON")->required();
  cmd->add_option("--data", opt->data,
                  "dataset CSV (force_norm,angle,distance,label[,user][,t]) or a recording's directory")->required();
  cmd->add_option("--config", opt->config, "YAML configuration for the posterior filter (default: config/default.yaml)");
  cmd->add_option("--features", opt->features,
                  "paper or rich: checked against the inputs the model file names (default: the model's)");
  cmd->add_option("--dt", opt->dt, "row period when the data has no t column [s] (required then; lab recordings: 0.01)")
      ->check(in_range(1e-6, 10.0));
  cmd->add_option("--splice", opt->splice,
                  "also stream the rows cut into MIN-MAX s chunks within each class, shuffled (e.g. 1-3)");
  cmd->add_option("--splice-seed", opt->splice_seed, "seed of the chunk lengths and order (default 1)");
  cmd->add_flag("--json", opt->json, "print one JSON object instead of tables");
  cmd->callback([&run, opt] { run = [opt] { return opt->run(); }; });
}

const Registrar registrar(40, add_evaluate);
}  // namespace

}  // namespace sharc::cli
