// Batch execution of subcommands (see batch.h).
#include "batch.h"

#include "levelset/base/atomic_file.h"
#include "levelset/base/error.h"
#include "levelset/surfels/file_gate.h"
#include "levelset/base/parallel.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <map>
#include <new>
#include <mutex>
#include <thread>

namespace surfeltex::cli {
namespace {
std::mutex& print_mutex() {
  static std::mutex m;
  return m;
}
} // namespace

void BatchOptions::add_to(CLI::App& app, const std::string& output_help) {
  // Not CLI::ExistingFile: every input goes through the input gate of its reader, so a missing
  // file, a folder or a FIFO is bad input (exit 1) of that input only, named in the message.
  app.add_option("inputs", inputs, "Input model(s)")->required();
  app.add_option("-o,--output", output, output_help);
  app.add_option("--out-dir", out_dir, "Folder for the outputs of several inputs (created if missing)");
  app.add_option("-j,--jobs", jobs, "Inputs processed at the same time")->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", quiet, "No progress bars or summaries (errors are still printed)");
  app.add_option("--stats", stats_path, "Write timings per stage and figures per input to this JSON file");
}

void BatchOptions::validate() const {
  if (!output.empty() && inputs.size() > 1)
    throw levelset::usage_error("-o names one output but " + std::to_string(inputs.size()) +
                                " inputs were given; use --out-dir");
}

std::string BatchOptions::output_for(const std::string& input, const std::string& suffix,
                                     bool default_beside_input) const {
  validate();
  if (!output.empty()) return output;
  const std::filesystem::path in(input);
  std::filesystem::path dir = out_dir.empty() ? (default_beside_input ? in.parent_path() : std::filesystem::path("."))
                                              : std::filesystem::path(out_dir);
  return (dir / (in.stem().string() + suffix)).string();
}

void check_batch_files(const BatchOptions& options, const OutputsOf& outputs_of,
                       const std::vector<std::string>& read_also) {
  namespace fs = std::filesystem;
  options.validate();
  std::vector<fs::path> inputs(options.inputs.begin(), options.inputs.end());
  for (const std::string& file : read_also) {
    levelset::surfels::check_input_file(file); // a texture or mesh that is a FIFO fails now, not per input
    inputs.emplace_back(file);
  }
  std::vector<fs::path> outputs;
  std::map<fs::path, std::string> written_for; // resolved output -> the input it is written for
  for (const std::string& input : options.inputs) {
    for (const std::string& out : outputs_of(input)) {
      std::error_code ec;
      fs::path resolved = fs::weakly_canonical(fs::absolute(out), ec);
      if (ec) resolved = fs::absolute(out).lexically_normal();
      const auto [it, fresh] = written_for.emplace(resolved, input);
      if (!fresh && it->second != input)
        throw levelset::usage_error("the inputs " + it->second + " and " + input + " would both write " + out +
                                    "; rename one or run them with different --out-dir");
      outputs.emplace_back(out);
    }
  }
  if (!options.stats_path.empty()) outputs.emplace_back(options.stats_path);
  levelset::surfels::check_outputs(inputs, outputs);
}

std::string error_line(const std::string& input, const std::string& what) {
  if (what.rfind(input + ":", 0) == 0) return what;
  return input + ": " + what;
}

void say(bool quiet, const std::string& line) {
  if (quiet) return;
  const std::lock_guard lock(print_mutex());
  std::cout << line << "\n" << std::flush;
}

void warn(const std::string& line) {
  const std::lock_guard lock(print_mutex());
  std::cerr << "surfeltex: warning: " << line << "\n" << std::flush;
}

std::function<int()> usage_guard(std::function<int()> runner) {
  return [runner = std::move(runner)]() {
    try {
      return runner();
    } catch (const levelset::Error& e) {
      if (e.kind() != levelset::ErrorKind::Usage) throw;
      std::cerr << "surfeltex: error: " << e.what() << "\n";
      return 2;
    }
  };
}

int run_batch(const std::string& command, const BatchOptions& options, const Job& job) {
  options.validate();
  if (!options.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir, ec);
    if (ec) throw levelset::internal_error("cannot create output folder: " + ec.message(), {.file = options.out_dir});
  }
  const std::size_t n = options.inputs.size();
  const int workers = int(std::min<std::size_t>(std::size_t(std::max(options.jobs, 1)), n));
  if (workers > 1) levelset::set_thread_count(std::max(1, int(std::thread::hardware_concurrency()) / workers));

  SigintGuard sigint;
  reset_cancel();
  std::vector<nlohmann::json> results(n);
  std::vector<char> ok(n, 0);
  std::atomic<std::size_t> next{0};
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      const std::string& input = options.inputs[i];
      nlohmann::json stats;
      stats["input"] = input;
      if (cancel_requested()) {
        stats["ok"] = false;
        stats["error"] = "cancelled";
        results[i] = std::move(stats);
        continue;
      }
      const std::string label = n > 1 ? std::filesystem::path(input).filename().string() : std::string();
      ProgressBar bar(label, options.quiet);
      try {
        job(input, bar, stats);
        stats["ok"] = true;
        ok[i] = 1;
      } catch (const std::exception& e) {
        const std::string what = dynamic_cast<const std::bad_alloc*>(&e) != nullptr
                                     ? std::string("out of memory (") + e.what() + ")"
                                     : std::string(e.what());
        stats["ok"] = false;
        stats["error"] = what;
        const std::lock_guard lock(print_mutex());
        std::cerr << "surfeltex: error: " << error_line(input, what) << "\n";
      }
      nlohmann::json stages = nlohmann::json::object();
      for (const StageTime& s : bar.stages()) stages[s.name] = stages.value(s.name, 0.0) + s.seconds;
      stats["seconds"] = stages;
      results[i] = std::move(stats);
    }
  };
  if (workers <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  const auto succeeded = std::size_t(std::count(ok.begin(), ok.end(), 1));
  if (!options.stats_path.empty()) {
    nlohmann::json doc;
    doc["command"] = command;
    doc["inputs"] = results;
    doc["succeeded"] = succeeded;
    doc["failed"] = n - succeeded;
    levelset::write_file_atomically(options.stats_path, doc.dump(2) + "\n");
  }
  if (n > 1) say(options.quiet, command + ": " + std::to_string(succeeded) + " of " + std::to_string(n) + " succeeded");
  return succeeded == n ? 0 : 1;
}

} // namespace surfeltex::cli
