//! sharc: command-line front end of the shared admittance controller.
#include "commands.hpp"

#include "io/error.hpp"
#include "sharc/config_error.hpp"

#include <algorithm>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"sharc - intention-aware shared admittance control (Cacace, Finzi, Lippiello 2018)"};
  app.require_subcommand(1);
  sharc::cli::Run run;
  auto commands = sharc::cli::registry();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, add] : commands) add(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return run ? run() : 2;
  } catch (const sharc::io::InputError& e) {
    std::cerr << "sharc: error: " << e.what() << "\n";
    return 2;
  } catch (const sharc::ConfigError& e) {
    std::cerr << "sharc: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sharc: internal error: " << e.what() << "\n";
    return 1;
  }
}
