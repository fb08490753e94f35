// surfeltex render IN.sfl... -o VIEW.png [--view V] [--size WxH]: headless surfel splatting.
#include "command.h"
#include "steps.h"

#include <memory>

namespace surfeltex::cli {
namespace {

Runner setup(CLI::App& app) {
  struct Options {
    BatchOptions batch;
    std::string view = "front";
    std::string size = "800x800";
    std::vector<double> background;
  };
  auto o = std::make_shared<Options>();
  o->batch.add_to(app, "Output image (.png, .jpg, .tif, ...) [default: IN.png beside the input]");
  app.add_option("--view", o->view, "front|back|left|right|top|bottom or AZIMUTH,ELEVATION in degrees")
      ->capture_default_str();
  app.add_option("--size", o->size, "Image size WxH")->capture_default_str();
  app.add_option("--background", o->background, "Background colour r,g,b in 0..1 [default 1,1,1]")
      ->delimiter(',')
      ->expected(3);
  return usage_guard([o]() {
    auto ro = render_options(o->view, o->size);
    if (!o->background.empty()) ro.background = to_vec3(o->background, "--background");
    check_batch_files(o->batch,
                      [o](const std::string& input) { return std::vector<std::string>{o->batch.output_for(input, ".png")}; });
    return run_batch("render", o->batch, [o, ro](const std::string& input, ProgressBar& bar, nlohmann::json& stats) {
      const std::string out = o->batch.output_for(input, ".png");
      const auto model = read_model(input, bar);
      render(model, ro, out, bar);
      stats["output"] = out;
      say(o->batch.quiet, input + " -> " + out);
    });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(render, "Render surfel models to images (headless splatting)", surfeltex::cli::setup);
