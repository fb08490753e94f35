#pragma once
/// @file command.h
/// @brief Registry of `surfeltex` subcommands.
///
/// Each subcommand lives in its own `cmd_<name>.cpp` and registers itself with
/// `SURFELTEX_COMMAND(name, "one-line help", setup)`, where `setup(CLI::App&)` adds the
/// subcommand's options and returns the function that runs it. The runner returns the
/// process exit code (0 ok, 1 bad input); usage errors are CLI11's and exit 2.
/// Errors are reported by throwing; main prints `surfeltex: error: WHAT` once.

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace surfeltex::cli {

using Runner = std::function<int()>;
using Setup = std::function<Runner(CLI::App& subcommand)>;

struct Command {
  std::string name;
  std::string help;
  Setup setup;
};

/// All registered subcommands, in registration order.
std::vector<Command>& commands();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string help, Setup setup) {
    commands().push_back({std::move(name), std::move(help), std::move(setup)});
  }
};

} // namespace surfeltex::cli

#define SURFELTEX_COMMAND(name, help, setup) \
  static ::surfeltex::cli::CommandRegistrar surfeltex_command_registrar_##name(#name, help, setup)
