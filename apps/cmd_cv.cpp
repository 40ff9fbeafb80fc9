//! `sharc cv`: K-fold cross-validation by contiguous blocks (learn/folds.hpp): train on K-1 folds,
//! stream the held-out one through the controller's intention code in block order and spliced
//! (learn/stream.hpp), pool the figures.
#include "commands.hpp"
#include "common.hpp"
#include "learn_cli.hpp"

#include "io/error.hpp"
#include "learn/dataset.hpp"
#include "learn/folds.hpp"
#include "learn/metrics.hpp"
#include "learn/progress.hpp"
#include "sharc/random.hpp"
#include "learn/stream.hpp"
#include "learn/trainer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>

namespace sharc::cli {

namespace {

struct CvCommand {
  std::string data, hidden, split = "class-blocks", arch = "memory", splice = "1-3", config, features = "paper";
  int folds = 5, splice_repeats = 3;
  double dt = 0.0;
  std::uint64_t splice_seed = 1;
  learn::TrainOptions train;
  double memory_impulse = 0.0, memory_hold = -1.0;
  bool json = false, quiet = false;

  // The pooled figures of every fold, in block order and spliced, and each fold's own.
  struct Pooled {
    learn::StreamReport block, spliced;
    std::vector<double> accuracy;  // per-sample accuracy of each fold, block order
    nlohmann::json folds = nlohmann::json::array();
    double mean = 0.0, std_dev = 0.0;  // of `accuracy`
  };

  int run() {
    learn::apply_arch(parse_arch(arch), train);
    apply_features(parse_features(features), train);
    if (!hidden.empty()) train.hidden = parse_hidden(hidden);
    if (memory_impulse > 0.0) train.memory.impulse = memory_impulse;
    if (memory_hold >= 0.0) train.memory.hold_time = memory_hold;
    if (split != "class-blocks" && split != "blocks" && split != "users")
      throw io::InputError("--split", 0, 0, "'" + split + "': expected class-blocks, blocks or users");
    const learn::SpliceOptions sp = parse_splice(splice, splice_seed);
    const auto doc = io::load_yaml(or_default(config, "config/default.yaml"));
    const ControllerConfig cfg = io::controller_config(doc);

    const learn::Dataset d = learn::read_dataset(data);
    if (d.class_names.size() < 2) throw io::InputError(data, 0, 0, "only one class: nothing to cross-validate");
    require_time_base(d, dt);
    if (train.rich_inputs) learn::require_inputs(d, InputLayout::Rich);
    learn::StreamOptions so;
    so.intention = cfg.intention;
    so.default_dt = dt;
    so.max_gap = cfg.safety.max_dt;
    train.stream = so;
    const auto k = static_cast<std::size_t>(folds);
    if (d.size() < 2 * k) throw io::InputError(data, 0, 0, "too few rows for " + std::to_string(k) + " folds");
    if (split == "users") require_users(d, k);
    const learn::Folds f = split == "blocks"  ? learn::contiguous_folds(d.size(), k)
                           : split == "users" ? learn::user_folds(d.user, k)
                                              : learn::class_block_folds(d.y, d.class_names.size(), k);
    const Pooled p = run_folds(d, f, so, sp);
    if (json) print_json(d, p, sp);
    else print_tables(d, f, p, sp);
    return 0;
  }

  // --split users holds out whole users: the file needs their column, and at least one user per fold.
  void require_users(const learn::Dataset& d, std::size_t k) const {
    if (!d.has_user()) throw io::InputError(data, 1, 0, "--split users: the data has no user column");
    std::vector<int> seen;
    for (int u : d.user)
      if (std::find(seen.begin(), seen.end(), u) == seen.end()) seen.push_back(u);
    if (seen.size() < k)
      throw io::InputError(data, 0, 0, "--split users: " + std::to_string(seen.size()) + " users for " +
                                           std::to_string(k) + " folds (--folds at most the number of users)");
  }

  // Fold j: train on the other folds with seed + j, stream the held-out fold in block order and in
  // `splice_repeats` spliced orders.
  Pooled run_folds(const learn::Dataset& d, const learn::Folds& f, const learn::StreamOptions& so,
                   const learn::SpliceOptions& sp) const {
    const std::size_t k = f.size();
    Pooled p{learn::StreamReport(d.class_names), learn::StreamReport(d.class_names), {}, nlohmann::json::array()};
    learn::ProgressBar bar("cv", k, !quiet && !json);
    for (std::size_t j = 0; j < k; ++j) {
      const learn::Split s = learn::fold_split(f, j);
      const learn::Dataset train_part = learn::subset(d, s.train);
      const learn::Dataset test_part = learn::subset(d, s.test);
      learn::TrainOptions o = train;
      o.seed = train.seed + j;
      const auto result = learn::train_mlp(train_part, o);
      const learn::StreamReport block = learn::evaluate_stream(result.model, test_part, so);
      learn::StreamReport spliced(d.class_names);
      for (int r = 0; r < splice_repeats; ++r) {
        learn::SpliceOptions one = sp;
        one.seed = derive_seed(sp.seed, j * 1000 + static_cast<std::size_t>(r));
        spliced.add(learn::evaluate_stream(result.model, learn::splice(test_part, one, so), so));
      }
      p.block.add(block);
      p.spliced.add(spliced);
      p.accuracy.push_back(block.per_sample.accuracy());
      p.folds.push_back({{"fold", j},
                         {"test_rows", s.test.size()},
                         {"train_rows", s.train.size()},
                         {"accuracy", block.per_sample.accuracy()},
                         {"balanced_accuracy", block.per_sample.balanced_accuracy()},
                         {"streamed_accuracy", block.streamed.accuracy()},
                         {"spliced_streamed_accuracy", spliced.streamed.accuracy()},
                         {"epochs", result.epochs_run}});
      bar.update(j + 1, "fold " + std::to_string(j + 1) + " acc " + std::to_string(100.0 * block.per_sample.accuracy()).substr(0, 5) + "%");
    }
    bar.finish();
    double var = 0.0;
    for (double a : p.accuracy) p.mean += a / static_cast<double>(k);
    for (double a : p.accuracy) var += (a - p.mean) * (a - p.mean) / static_cast<double>(k > 1 ? k - 1 : 1);
    p.std_dev = std::sqrt(var);
    return p;
  }

  void print_json(const learn::Dataset& d, const Pooled& p, const learn::SpliceOptions& sp) const {
    nlohmann::json j = p.block.to_json();
    j["data"] = data;
    j["samples"] = d.size();
    j["folds"] = p.folds;
    j["split"] = split;
    j["arch"] = arch;
    j["features"] = features;
    j["labels"] = d.class_names;
    j["mean_accuracy"] = p.mean;
    j["std_accuracy"] = p.std_dev;
    j["spliced"] = p.spliced.to_json();
    j["spliced"]["chunk_seconds"] = {sp.min_s, sp.max_s};
    j["spliced"]["seed"] = sp.seed;
    j["spliced"]["repeats"] = splice_repeats;
    j["spliced_streamed_accuracy"] = p.spliced.streamed.accuracy();
    std::cout << j.dump(1) << "\n";
  }

  void print_tables(const learn::Dataset& d, const learn::Folds& f, const Pooled& p,
                    const learn::SpliceOptions& sp) const {
    std::printf("%d-fold cross-validation by %s on %s (%zu rows), arch %s, seed %llu\n", folds,
                split == "blocks"  ? "contiguous blocks of the file"
                : split == "users" ? "users (each held-out user's rows streamed as recorded)"
                                   : "contiguous blocks of each class",
                data.c_str(),
                d.size(), arch.c_str(), static_cast<unsigned long long>(train.seed));
    for (std::size_t j = 0; j < f.size(); ++j)
      std::printf("  fold %zu: %6zu test rows, per-sample accuracy %.2f%%, streamed %.2f%%, spliced %.2f%%\n", j + 1,
                  f[j].size(), 100.0 * p.accuracy[j], 100.0 * p.folds[j]["streamed_accuracy"].get<double>(),
                  100.0 * p.folds[j]["spliced_streamed_accuracy"].get<double>());
    std::printf("mean fold accuracy %.2f%% (std %.2f); pooled:\n\n", 100.0 * p.mean, 100.0 * p.std_dev);
    print_stream_report("streamed in block order", p.block, true);
    char title[200];
    std::snprintf(title, sizeof title, "\nstreamed spliced (chunks of %g-%g s per class, shuffled; %d orders per fold, seed %llu)",
                  sp.min_s, sp.max_s, splice_repeats, static_cast<unsigned long long>(sp.seed));
    print_stream_report(title, p.spliced, false);
  }
};

void add_cv(CLI::App& app, Run& run) {
  auto opt = std::make_shared<CvCommand>();
  CLI::App* cmd = app.add_subcommand("cv", "cross-validate the classifier by contiguous blocks");
  cmd->add_option("--data", opt->data, "dataset CSV (force_norm,angle,distance,label[,user][,t]) or a recording's directory")
      ->required();
  cmd->add_option("--dt", opt->dt, "row period when the data has no t column [s] (required then; lab recordings: 0.01)")
      ->check(in_range(1e-6, 10.0));
  cmd->add_option("--folds", opt->folds, "number of folds (default 5)")->check(in_range(2, 100));
  cmd->add_option("--split", opt->split,
                  "class-blocks (default): each class's rows cut into K contiguous chunks; blocks: the file cut into K; "
                  "users: the users cut into K groups, each held-out user's rows streamed as recorded (needs a user column)");
  cmd->add_option("--arch", opt->arch, "memory (default: the three features and the direction memory) or paper (3-25-C)");
  cmd->add_option("--features", opt->features,
                  "paper (default) or rich: and the force rate, commanded velocity and push age (with --arch memory; "
                  "needs the motion columns)");
  cmd->add_option("--hidden", opt->hidden, "hidden layer widths (default 25)");
  cmd->add_option("--memory-impulse", opt->memory_impulse, "direction memory: impulse that renews it [N s] (default 2)")
      ->check(in_range(1e-3, 1e3));
  cmd->add_option("--memory-hold", opt->memory_hold, "direction memory: time constant while any force acts [s] (default 0.2; 0: none)")
      ->check(in_range(0.0, 1e3));
  cmd->add_option("--splice", opt->splice, "chunk durations of the spliced stream, MIN-MAX [s] (default 1-3)");
  cmd->add_option("--splice-seed", opt->splice_seed, "seed of the spliced streams (default 1)");
  cmd->add_option("--splice-repeats", opt->splice_repeats, "spliced orders per fold, pooled (default 3)")->check(in_range(1, 100));
  cmd->add_option("--config", opt->config, "YAML configuration for the posterior filter (default: config/default.yaml)");
  cmd->add_option("--seed", opt->train.seed, "seed of fold 1 (fold j uses seed + j - 1)");
  cmd->add_option("--epochs", opt->train.max_epochs, "maximum epochs per fold (default 200)")->check(in_range(1, 100000));
  cmd->add_flag("--balanced", opt->train.balance_classes, "weight classes inversely to their frequency");
  cmd->add_flag("--json", opt->json, "print one JSON object instead of tables");
  cmd->add_flag("--quiet", opt->quiet, "no progress bar");
  cmd->callback([&run, opt] { run = [opt] { return opt->run(); }; });
}

const Registrar registrar(50, add_cv);
}  // namespace

}  // namespace sharc::cli
