// surfeltex import MODEL.ply|.obj|.off|.xyzn... -o MODEL.sfl: meshes / point files to SFL surfels.
#include "command.h"
#include "steps.h"

#include <memory>

namespace surfeltex::cli {
namespace {

Runner setup(CLI::App& app) {
  auto batch = std::make_shared<BatchOptions>();
  auto output = std::make_shared<OutputFormatCli>();
  batch->add_to(app, "Output SFL or PLY [default: MODEL.sfl beside the input]");
  output->add_to(app);
  return usage_guard([batch, output]() {
    check_batch_files(*batch, [batch, output](const std::string& input) {
      return std::vector<std::string>{output->output_for(*batch, input, ".sfl")};
    });
    return run_batch("import", *batch, [batch, output](const std::string& input, ProgressBar& bar, nlohmann::json& stats) {
      const std::string out = output->output_for(*batch, input, ".sfl");
      const auto model = read_model(input, bar);
      write_model(model, out, bar, output->save_options());
      stats["output"] = out;
      stats["surfels"] = model.cloud.size();
      say(batch->quiet, input + " -> " + out + ": " + std::to_string(model.cloud.size()) + " surfels");
    });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(import, "Convert .ply/.obj/.off/.xyzn models to SFL surfels (normals computed when absent)",
                  surfeltex::cli::setup);
