#include "commands.hpp"
#include "common.hpp"

#include "io/atomic_file.hpp"
#include "io/replay.hpp"

#include <iostream>
#include <memory>

namespace sharc::cli {

namespace {
void add_replay(CLI::App& app, Run& run) {
  struct Options {
    std::string config, model, input, out;
    bool no_model = false;
    std::string pose = "recorded";
  };
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("replay", "run the controller over a recorded sensor stream");
  cmd->add_option("--config", opt->config, "YAML configuration (default: config/default.yaml)");
  cmd->add_option("--model", opt->model, "classifier model JSON (default: models/default.json)");
  cmd->add_flag("--no-model", opt->no_model, "run without intention estimation");
  cmd->add_option("--input", opt->input, "stream CSV: t,x,y,z,fx,fy,fz[,qx,qy,qz,qw][,tx,ty,tz][,age]")->required();
  cmd->add_option("--out", opt->out, "per-step result CSV")->required();
  cmd->add_option("--pose", opt->pose,
                  "measured pose: 'recorded' (the stream's) or 'command' (the previous command, an ideal robot: "
                  "for a stream recorded under another controller)")
      ->check(CLI::IsMember({"recorded", "command"}));
  cmd->callback([&run, opt] {
    run = [opt] {
      const auto doc = io::load_yaml(or_default(opt->config, "config/default.yaml"));
      const ControllerConfig config = io::controller_config(doc);
      std::optional<MlpModel> model;
      if (!opt->no_model) model = io::load_model(or_default(opt->model, "models/default.json")).model;
      const auto stream = io::read_csv(opt->input, io::stream_schema());
      io::validate_stream(stream);
      Controller controller(config, std::move(model));
      io::AtomicFile out(opt->out);
      const auto summary = io::replay(controller, stream, out.stream(),
                                      opt->pose == "command" ? io::PoseSource::Command : io::PoseSource::Recorded);
      out.commit();
      std::cout << "replayed " << summary.rows << " steps (" << summary.rows_not_ok << " not ok); targets selected "
                << summary.counters.targets_selected << ", reached " << summary.counters.targets_reached
                << "; tracking holds " << summary.counters.tracking_holds
                << "; mode switches " << summary.mode_switches << " ("
                << (summary.seconds > 0.0 ? 60.0 * static_cast<double>(summary.mode_switches) / summary.seconds : 0.0)
                << " per minute over " << summary.seconds << " s; per minute by cause:";
      for (std::size_t k = 0; k < kModeChangeCauses; ++k) {
        const auto cause = static_cast<ModeChangeCause>(k);
        const double n = static_cast<double>(summary.mode_changes.count(cause));
        std::cout << (k ? ", " : " ") << to_string(cause) << ' ' << (summary.seconds > 0.0 ? 60.0 * n / summary.seconds : 0.0);
      }
      std::cout << "); wrote " << opt->out << "\n";
      return 0;
    };
  });
}

const Registrar registrar(10, add_replay);
}  // namespace

}  // namespace sharc::cli
