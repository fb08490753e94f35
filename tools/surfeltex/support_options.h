#pragma once
/// @file support_options.h
/// @brief The option set of the pipeline subcommands (parameterize, map, run), registered in
/// one place: batch options, texture mapping (map, run), parameterization.

#include "support_batch.h"
#include "support_model.h"

#include <CLI/CLI.hpp>

#include <string>

namespace surfeltex::cli {

struct PipelineCli {
  BatchOptions batch;
  ParameterizeCli param;
  MapCli map;
  bool with_map = false;

  /// Adds the batch options (`output_help` for -o), the mapping options if `mapping`, then
  /// the parameterization options to `app`.
  void add_to(CLI::App& app, const std::string& output_help, bool mapping);
  /// @throw UsageError naming `command` if the mapping options are on and no --texture was given
  void require_textures(const std::string& command) const;
};

} // namespace surfeltex::cli
