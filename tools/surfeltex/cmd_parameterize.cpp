// surfeltex parameterize IN.sfl... [-o OUT.sfl | --out-dir DIR]: first + second evolution, stores
// each surfel's sphere direction (NORMAL_INFO_THETA_PHI) in the output SFL.
#include "command.h"
#include "steps.h"

#include <memory>

namespace surfeltex::cli {
namespace {

Runner setup(CLI::App& app) {
  auto o = std::make_shared<PipelineCli>();
  o->add_to(app, "Output SFL [default: IN.param.sfl beside the input]", false);
  return usage_guard([o]() {
    (void)o->param.options(); // usage errors before any input is read
    check_batch_files(
        o->batch,
        [o](const std::string& input) { return std::vector<std::string>{o->output.output_for(o->batch, input, ".param.sfl")}; },
        o->read_also());
    return run_batch("parameterize", o->batch, [o](const std::string& input, ProgressBar& bar, nlohmann::json& stats) {
      const std::string out = o->output.output_for(o->batch, input, ".param.sfl");
      auto model = read_model(input, bar);
      const auto param = parameterize(model, o->param, bar, stats);
      const auto q = measure(model, param, o->param.mesh, bar, stats);
      write_model(model, out, bar, o->output.save_options());
      stats["output"] = out;
      say(o->batch.quiet, input + " -> " + out + ": " + q.summary() + "; " + frame_summary(param, o->param.options().sphere));
    });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(parameterize, "Compute the spherical parameterization of surfel models (stored in the SFL)",
                  surfeltex::cli::setup);
