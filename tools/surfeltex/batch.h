#pragma once
/// @file batch.h
/// @brief Batch execution of a subcommand over several inputs: `-j N` workers, one progress
/// bar per input, `--stats FILE.json`, one failure never stops or corrupts the others.
/// Usage errors are levelset::Error of kind Usage (levelset::usage_error), exit code 2.

#include "progress.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace surfeltex::cli {

/// Options every batch subcommand has.
struct BatchOptions {
  std::vector<std::string> inputs;
  std::string output;     ///< -o (single input only)
  std::string out_dir;    ///< --out-dir
  int jobs = 1;           ///< -j
  bool quiet = false;     ///< --quiet
  std::string stats_path; ///< --stats

  /// Adds inputs (positional), -o, --out-dir, -j, --quiet, --stats to `app`.
  void add_to(CLI::App& app, const std::string& output_help);
  /// Where the output of `input` goes: -o, else DIR/STEM + suffix (DIR = --out-dir, or the
  /// input's folder when `default_beside_input`). @throw Error (Usage)
  [[nodiscard]] std::string output_for(const std::string& input, const std::string& suffix,
                                       bool default_beside_input = true) const;
  /// Checks -o vs several inputs. @throw Error (Usage)
  void validate() const;
};

/// The files a run writes for one input.
using OutputsOf = std::function<std::vector<std::string>(const std::string& input)>;

/// The output gate of a batch, called before any work (levelset/surfels/file_gate.h). Refuses
/// (Error of kind Usage) two inputs whose outputs would be the same file, naming both (a
/// batch never renames outputs: `d1/m.sfl d2/m.sfl --out-dir od` is refused), and any output
/// (of `outputs_of` or --stats) that is an input, one of `read_also` (textures, anchors, a
/// mesh), another output of the run or an existing file that is not a regular file.
void check_batch_files(const BatchOptions& options, const OutputsOf& outputs_of,
                       const std::vector<std::string>& read_also = {});

/// Work for one input: fills `stats` (stage timings are added from the bar); throws on failure.
using Job = std::function<void(const std::string& input, ProgressBar& bar, nlohmann::json& stats)>;

/// Runs `job` for every input (`options.jobs` at a time). Failures are printed as
/// `surfeltex: error: FILE: WHAT` and recorded; the others go on. Writes --stats.
/// @return 0 if every input succeeded, 1 otherwise.
int run_batch(const std::string& command, const BatchOptions& options, const Job& job);

/// Wraps a runner so a usage error (levelset::Error of kind Usage) -> message + exit 2.
std::function<int()> usage_guard(std::function<int()> runner);

/// Error line for an input: `FILE: WHAT` (no doubled prefix if WHAT already names FILE).
[[nodiscard]] std::string error_line(const std::string& input, const std::string& what);

/// Prints a line on stdout unless quiet (serialised across workers).
void say(bool quiet, const std::string& line);
/// Prints `surfeltex: warning: LINE` on stderr, also when quiet (serialised across workers).
void warn(const std::string& line);

} // namespace surfeltex::cli
