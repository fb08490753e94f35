// surfeltex run IN... --texture 0=IMG [...] : parameterize + map (+ optional render) in one go.
#include "command.h"
#include "steps.h"

#include <filesystem>
#include <memory>

namespace surfeltex::cli {
namespace {

Runner setup(CLI::App& app) {
  struct Options : PipelineCli {
    bool render = false;
    std::string view = "front";
    std::string size = "800x800";
  };
  auto o = std::make_shared<Options>();
  o->add_to(app, "Output SFL [default: IN.textured.sfl beside the input]", true);
  app.add_flag("--render", o->render, "Also render the result to OUT.png");
  app.add_option("--view", o->view, "View of --render")->capture_default_str();
  app.add_option("--size", o->size, "Image size of --render, WxH")->capture_default_str();
  return usage_guard([o]() {
    o->require_textures("run");
    (void)o->param.options(); // usage errors before any input is read
    const auto upsampling = o->map.upsample_options();
    const auto ro = render_options(o->view, o->size);
    // [0] the SFL, [1] the image of --render
    const OutputsOf outputs_of = [o](const std::string& input) {
      std::vector<std::string> outputs{o->output.output_for(o->batch, input, ".textured.sfl")};
      if (o->render) outputs.push_back(std::filesystem::path(outputs[0]).replace_extension(".png").string());
      return outputs;
    };
    check_batch_files(o->batch, outputs_of, o->read_also());
    // Textures and anchors before the first parameterization: a bad one fails at once.
    const auto inputs = std::make_shared<const MappingInputs>(o->map.load());
    return run_batch("run", o->batch, [o, ro, outputs_of, inputs, upsampling](const std::string& input, ProgressBar& bar,
                                                                  nlohmann::json& stats) {
      const std::vector<std::string> outputs = outputs_of(input);
      const std::string& out = outputs[0];
      auto model = read_model(input, bar);
      auto param = parameterize(model, o->param, bar, stats);
      param.layout = levelset::spheremap::uv_layout_from_string(o->map.layout);
      const auto q = measure(model, param, o->param.mesh, bar, stats);
      const auto mapping = map(model, param, *inputs, bar, stats);
      if (upsampling) upsample(model, param, mapping, *inputs, *upsampling, bar, stats);
      write_model(model, out, bar, o->output.save_options());
      stats["output"] = out;
      if (o->render) {
        render(model, ro, outputs[1], bar);
        stats["image"] = outputs[1];
      }
      say(o->batch.quiet, input + " -> " + out + ": " + q.summary() + "; " + frame_summary(param, o->param.options().sphere));
    });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(run, "Parameterize and texture-map surfel models in one go", surfeltex::cli::setup);
