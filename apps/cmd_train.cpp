//! `sharc train`: backpropagation training of the intention classifier on a labelled dataset
//! (learn/trainer.hpp); the model is saved with its provenance.
#include "commands.hpp"
#include "common.hpp"
#include "learn_cli.hpp"

#include "io/error.hpp"
#include "io/model_json.hpp"
#include "learn/dataset.hpp"
#include "learn/progress.hpp"
#include "learn/provenance.hpp"
#include "learn/trainer.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace sharc::cli {

namespace {

struct TrainCommand {
  std::vector<std::string> data;
  std::string out, hidden, activation = "tanh", note, arch = "memory", features = "paper", splice;
  std::uint64_t splice_seed = 1;
  learn::TrainOptions train;
  double dt = 0.0, memory_impulse = 0.0, memory_hold = -1.0;
  bool quiet = false;

  // The command line that reproduces this model (recorded in its provenance).
  [[nodiscard]] std::string command_line() const {
    std::ostringstream c;
    c << "sharc train";
    for (const auto& d : data) c << " --data " << d;
    c << " --out " << out << " --arch " << arch;
    if (train.rich_inputs) c << " --features rich";
    if (!splice.empty()) c << " --splice " << splice << " --splice-seed " << splice_seed;
    if (dt > 0.0) c << " --dt " << dt;
    if (arch == "memory") c << " --memory-impulse " << train.memory.impulse << " --memory-hold " << train.memory.hold_time;
    c << " --hidden " << hidden << " --activation " << activation
      << " --seed " << train.seed << " --epochs " << train.max_epochs << " --batch " << train.batch_size << " --lr "
      << train.learning_rate << " --weight-decay " << train.weight_decay << " --val-fraction "
      << train.validation_fraction << " --patience " << train.patience << (train.balance_classes ? " --balanced" : "");
    return c.str();
  }

  int run() {
    learn::apply_arch(parse_arch(arch), train);
    apply_features(parse_features(features), train);
    if (hidden.empty()) {
      for (int h : train.hidden) hidden += (hidden.empty() ? "" : ",") + std::to_string(h);
    }
    train.hidden = parse_hidden(hidden);
    if (memory_impulse > 0.0) train.memory.impulse = memory_impulse;
    if (memory_hold >= 0.0) train.memory.hold_time = memory_hold;
    if (!activation_from_string(activation, train.activation) || train.activation == Activation::Linear)
      throw io::InputError("--activation", 0, 0, "'" + activation + "': expected tanh, relu or sigmoid");
    std::vector<learn::Dataset> parts;
    for (const auto& path : data) parts.push_back(learn::read_dataset(path));
    const learn::Dataset d = learn::concatenate(parts);
    // The direction memory is computed in row order and time (the t column, or --dt).
    if (arch != "paper") require_time_base(d, dt);
    if (train.rich_inputs) learn::require_inputs(d, InputLayout::Rich);
    train.stream.default_dt = dt;
    // Trained on the spliced stream: the rows in chunks shuffled across classes, the inputs with history
    // computed across the joins (to check what a recogniser makes of them).
    const learn::Dataset spliced =
        splice.empty() ? learn::Dataset{} : learn::splice(d, parse_splice(splice, splice_seed), train.stream);
    const learn::Dataset& rows = splice.empty() ? d : spliced;
    if (d.class_names.size() < 2)
      throw io::InputError(d.file, 0, 0, "only one class ('" + d.class_names.front() + "'): nothing to learn");

    learn::ProgressBar bar("train", static_cast<std::size_t>(train.max_epochs), !quiet);
    const auto result = learn::train_mlp(rows, train, [&](const learn::EpochReport& r) {
      char status[96];
      std::snprintf(status, sizeof status, "epoch %d loss %.4f val acc %.2f%%", r.epoch, r.train_loss,
                    100.0 * r.validation_accuracy);
      bar.update(static_cast<std::size_t>(r.epoch), status);
    });
    bar.finish();

    nlohmann::json prov = learn::training_provenance(rows, result, train.seed, arch, command_line());
    prov["data"] = data;
    prov["data_fnv1a64"] = nlohmann::json::array();
    for (const auto& path : data) prov["data_fnv1a64"].push_back(learn::file_fingerprint(path));
    if (!note.empty()) prov["note"] = note;
    io::save_model(out, result.model, prov);

    std::printf("trained %zu-", result.model.num_inputs());
    for (int h : train.hidden) std::printf("%d-", h);
    std::printf("%zu MLP on %zu rows (%zu train, %zu validation) of %s\n", d.class_names.size(), d.size(),
                result.train_rows, result.validation_rows, d.file.c_str());
    std::printf("epochs %d (best %d), train accuracy %.2f%%, ", result.epochs_run, result.best_epoch,
                100.0 * result.train_accuracy);
    if (result.validation_rows > 0)
      std::printf("validation accuracy %.2f%%\nwrote %s\n", 100.0 * result.validation_accuracy, out.c_str());
    else
      std::printf("no validation rows (--val-fraction 0: the epoch of lowest training loss kept)\nwrote %s\n", out.c_str());
    return 0;
  }
};

void add_train(CLI::App& app, Run& run) {
  auto opt = std::make_shared<TrainCommand>();
  CLI::App* cmd = app.add_subcommand("train", "train the intention classifier (MLP, backpropagation) on a dataset");
  cmd->add_option("--data", opt->data,
                  "dataset CSV (force_norm,angle,distance,label[,user][,t]) or a recording's directory; repeat to "
                  "train on several")
      ->required();
  cmd->add_option("--out", opt->out, "model JSON to write")->required();
  cmd->add_option("--arch", opt->arch,
                  "memory (default): the three features and the direction memory, 5-25-C, the best measured on the lab "
                  "recordings; paper: the paper's 3-25-C on the three features");
  cmd->add_option("--features", opt->features,
                  "paper (default): the paper's three features (with the direction memory under --arch memory); rich: "
                  "and the force rate, commanded velocity along and across the path and push age (docs/LEARNING.md; "
                  "needs the motion columns of sharc generate --features rich, or a recording)");
  cmd->add_option("--splice", opt->splice,
                  "train on the rows cut into MIN-MAX s chunks within each class and shuffled (e.g. 1-3), the inputs with "
                  "history computed across the joins");
  cmd->add_option("--splice-seed", opt->splice_seed, "seed of the training splice (default 1)");
  cmd->add_option("--dt", opt->dt, "row period when the data has no t column [s] (the direction memory needs it; lab "
                                   "recordings: 0.01)")->check(in_range(1e-6, 10.0));
  cmd->add_option("--memory-impulse", opt->memory_impulse, "direction memory: impulse that renews it [N s] (default 2)")
      ->check(in_range(1e-3, 1e3));
  cmd->add_option("--memory-hold", opt->memory_hold,
                  "direction memory: time constant while any force acts [s] (default 0.2; 0: none)")->check(in_range(0.0, 1e3));
  cmd->add_option("--hidden", opt->hidden, "hidden layer widths, e.g. 25 or 32,16 (default 25, as the paper)");
  cmd->add_option("--activation", opt->activation, "hidden activation: tanh, relu, sigmoid (default tanh)");
  cmd->add_option("--seed", opt->train.seed, "seed of initialisation and shuffling (default 1)");
  cmd->add_option("--epochs", opt->train.max_epochs, "maximum epochs (default 200)")->check(in_range(1, 100000));
  cmd->add_option("--batch", opt->train.batch_size, "mini-batch size (default 64)")->check(in_range(1, 1 << 20));
  cmd->add_option("--lr", opt->train.learning_rate, "Adam learning rate (default 0.003)")->check(in_range(1e-7, 1.0));
  cmd->add_option("--weight-decay", opt->train.weight_decay, "L2 penalty on weights (default 1e-5)")->check(in_range(0.0, 1.0));
  cmd->add_option("--val-fraction", opt->train.validation_fraction,
                  "tail of each class held out for early stopping (default 0.15; 0: none)")->check(in_range(0.0, 0.5));
  cmd->add_option("--patience", opt->train.patience, "epochs without improvement before stopping (default 20)")
      ->check(in_range(1, 100000));
  cmd->add_flag("--balanced", opt->train.balance_classes, "weight classes inversely to their frequency");
  cmd->add_option("--note", opt->note, "free text recorded in the model's provenance (e.g. how the data was made)");
  cmd->add_flag("--quiet", opt->quiet, "no progress bar");
  cmd->callback([&run, opt] { run = [opt] { return opt->run(); }; });
}

const Registrar registrar(30, add_train);
}  // namespace

}  // namespace sharc::cli
