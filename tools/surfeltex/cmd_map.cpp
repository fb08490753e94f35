// surfeltex map IN.sfl... --texture 0=IMG [--texture 1=IMG] [--anchors A.json] -o OUT.sfl:
// texture coordinates and colours from the stored parameterization and the anchors.
#include "command.h"
#include "steps.h"

#include <memory>

namespace surfeltex::cli {
namespace {

Runner setup(CLI::App& app) {
  auto o = std::make_shared<PipelineCli>();
  o->add_to(app, "Output SFL [default: IN.textured.sfl beside the input]", true);
  return usage_guard([o]() {
    o->require_textures("map");
    (void)o->param.options(); // usage errors before any input is read
    const auto upsampling = o->map.upsample_options();
    const OutputsOf outputs_of = [o](const std::string& input) {
      return std::vector<std::string>{o->output.output_for(o->batch, input, ".textured.sfl")};
    };
    check_batch_files(o->batch, outputs_of, o->read_also());
    const auto inputs = std::make_shared<const MappingInputs>(o->map.load());
    return run_batch("map", o->batch, [o, inputs, upsampling](const std::string& input, ProgressBar& bar, nlohmann::json& stats) {
      const std::string out = o->output.output_for(o->batch, input, ".textured.sfl");
      auto model = read_model(input, bar);
      const auto param = stored_or_new_parameterization(
          model, o->param, levelset::spheremap::uv_layout_from_string(o->map.layout), o->batch.quiet, bar, stats);
      const auto mapping = map(model, param, *inputs, bar, stats);
      if (upsampling) upsample(model, param, mapping, *inputs, *upsampling, bar, stats);
      write_model(model, out, bar, o->output.save_options());
      stats["output"] = out;
      say(o->batch.quiet, input + " -> " + out);
    });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(map, "Texture-map parameterized surfel models from images and anchors", surfeltex::cli::setup);
