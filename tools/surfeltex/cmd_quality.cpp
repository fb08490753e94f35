// surfeltex quality OUT.sfl... [--mesh M.off] [--json]: quality of the stored parameterization.
#include "command.h"
#include "support_batch.h"
#include "support_model.h"

#include <iostream>
#include <memory>

namespace surfeltex::cli {
namespace {

Runner setup(CLI::App& app) {
  struct Options {
    BatchOptions batch;
    std::string mesh;
    bool json = false;
    bool strict = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("inputs", o->batch.inputs, "Parameterized SFL file(s)")->required()->check(CLI::ExistingFile);
  app.add_option("--mesh", o->mesh, "Triangle mesh (.off, same vertex order): flips and distortion")
      ->check(CLI::ExistingFile);
  app.add_option("-j,--jobs", o->batch.jobs, "Inputs processed at the same time")->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", o->batch.quiet, "No progress bars");
  app.add_option("--stats", o->batch.stats_path, "Write the figures to this JSON file");
  app.add_flag("--json", o->json, "Print the figures as JSON on stdout");
  app.add_flag("--strict", o->strict,
               "Fail (exit 1) unless the map is one-to-one: every surfel mapped to a direction of its own, "
               "no triangle flipped or collapsed");
  return usage_guard([o]() {
    return run_batch("quality", o->batch, [o](const std::string& input, ProgressBar& bar, nlohmann::json& stats) {
      LoadedModel model = read_model(input, bar);
      const auto param = levelset::mapping::load_parameterization(model.scene, model.surfels);
      const auto q = run_quality(model, param, o->mesh, bar, stats);
      if (o->json) {
        nlohmann::json j = stats["quality"];
        j["input"] = input;
        say(false, j.dump());
      } else {
        say(false, input + ": " + quality_summary(q));
      }
      if (o->strict && (q.mapped != q.surfels || q.coincident > 0 ||
                        (q.mesh && (q.mesh->flipped > 0 || q.mesh->collapsed > 0))))
        throw std::runtime_error("quality check failed: " + quality_summary(q));
    });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(quality, "Report the quality of stored parameterizations (fold-overs, flips, distortion)",
                  surfeltex::cli::setup);
