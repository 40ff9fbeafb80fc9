#pragma once
//! Sub-commands of the `sharc` tool. Each `cmd_*.cpp` registers itself with a static Registrar; the
//! registration function adds its CLI11 sub-command and sets `run` when that sub-command is chosen.
//! `run` returns the process exit code (0 ok, 2 bad input, 1 internal failure).

#include <CLI/CLI.hpp>

#include <functional>
#include <vector>

namespace sharc::cli {

using Run = std::function<int()>;
using Register = void (*)(CLI::App& app, Run& run);

//! Registered sub-commands, in registration order.
inline std::vector<std::pair<int, Register>>& registry() {
  static std::vector<std::pair<int, Register>> r;
  return r;
}

//! `order` sorts the commands in the help text (lower first).
struct Registrar {
  Registrar(int order, Register f) { registry().emplace_back(order, f); }
};

}  // namespace sharc::cli
