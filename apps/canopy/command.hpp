#pragma once
/// @file Subcommand registry of the `canopy` command. Each cmd_*.cpp defines
///   static const canopy::cli::Registration reg("name", [](CLI::App& app) { ... });
/// and its callback adds one subcommand. Exit codes: 0 success, 1 planning failed,
/// 2 unusable input (docs/errors.md).
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace canopy::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitBadInput = 2;

/// Thrown by a command to end with a given exit code after printing `what()` (if not empty).
struct Exit {
  int code;
  std::string message;
};

using Registrar = std::function<void(CLI::App&)>;

struct Registration {
  Registration(std::string order_key, Registrar r);
};

/// All registered subcommands, sorted by their key (so --help lists them in a stable order).
std::vector<std::pair<std::string, Registrar>>& registry();

/// Exit code the running subcommand asked for (set by its callback).
int& exit_code();

}  // namespace canopy::cli
