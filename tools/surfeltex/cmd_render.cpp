// surfeltex render IN.sfl... -o VIEW.png [--view V] [--size WxH] [--textured -t ID=IMAGE]:
// headless surfel splatting, one colour per surfel or the textures at their resolution.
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
    bool textured = false;
    MapCli map; ///< only its texture sources and lookup options
  };
  auto o = std::make_shared<Options>();
  o->batch.add_to(app, "Output image (.png, .jpg, .tif, ...) [default: IN.png beside the input]");
  app.add_option("--view", o->view,
                 "front|back|left|right|top|bottom or AZIMUTH,ELEVATION in degrees")
      ->capture_default_str();
  app.add_option("--size", o->size, "Image size WxH")->capture_default_str();
  app.add_option("--background", o->background, "Background colour r,g,b in 0..1 [default 1,1,1]")
      ->delimiter(',')
      ->expected(3);
  app.add_flag("--textured", o->textured,
               "Draw the textures at their resolution: every pixel of a splat looks its texture up "
               "at the surfel's "
               "(u, v) plus the local Jacobian times its offset (the model must be mapped: "
               "TEXTURE_UV); needs "
               "--texture or an --anchors file naming the images");
  o->map.add_sources_to(app);
  o->map.add_lookup_to(app);
  return usage_guard([o]() {
    auto ro = render_options(o->view, o->size);
    if (!o->background.empty()) ro.background = to_vec3(o->background, "--background");
    const std::vector<std::string> texture_files = o->map.files();
    if (!o->textured && !texture_files.empty())
      throw levelset::usage_error("render: --texture and --anchors are for --textured");
    if (o->textured && o->map.textures.empty() && o->map.anchor_file_textures().empty())
      throw levelset::usage_error("render --textured: give at least one --texture ID=IMAGE (or an "
                                  "--anchors file naming textures)");
    check_batch_files(
        o->batch,
        [o](const std::string& input) {
          return std::vector<std::string>{o->batch.output_for(input, ".png")};
        },
        texture_files);
    std::shared_ptr<const MappingInputs> textures;
    if (o->textured) textures = std::make_shared<const MappingInputs>(o->map.load());
    return run_batch(
        "render", o->batch,
        [o, ro, textures](const std::string& input, ProgressBar& bar, nlohmann::json& stats) {
          const std::string out = o->batch.output_for(input, ".png");
          const auto model = read_model(input, bar);
          render(model, ro, out, bar, textures ? &textures->textures : nullptr);
          stats["output"] = out;
          stats["textured"] = o->textured;
          say(o->batch.quiet, input + " -> " + out);
        });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(render, "Render surfel models to images (headless splatting)",
                  surfeltex::cli::setup);
