#pragma once
//! Sub-commands of the `sharc` tool. Each registers itself on the CLI11 app and sets the function to
//! run; the function returns the process exit code (0 ok, 2 bad input, 1 internal failure).

#include <CLI/CLI.hpp>

#include <functional>

namespace sharc::cli {

using Run = std::function<int()>;

void add_replay(CLI::App& app, Run& run);

}  // namespace sharc::cli
