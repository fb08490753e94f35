// surfeltex demo [--out-dir out]: the README's main job on the bundled data -- star.sfl textured
// with earth.jpg (equirectangular default coordinates) plus an anchored uv-grid patch on the
// front spike, written as SFL and rendered to PNG, in seconds.
#include "command.h"
#include "steps.h"

#include "levelset/texturemap/anchors.h"

#include <glm/geometric.hpp>

#include <filesystem>
#include <memory>
#include <numbers>

namespace surfeltex::cli {
namespace {
namespace fs = std::filesystem;
namespace sm = levelset::spheremap;
namespace tx = levelset::texturemap;

/// Index of the surfel whose sphere direction is closest to `d`.
std::size_t surfel_towards(const sm::Parameterization& p, const levelset::Vec3& d) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < p.size(); ++i)
    if (glm::dot(p.directions[i], d) > glm::dot(p.directions[best], d)) best = i;
  return best;
}

Runner setup(CLI::App& app) {
  struct Options {
    std::string out_dir = "out";
    std::string data_dir = SURFELTEX_DATA_DIR;
    std::string size = "800x800";
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--out-dir", o->out_dir, "Output folder")->capture_default_str();
  app.add_option("--data-dir", o->data_dir, "Folder with models/star.sfl and textures/")->capture_default_str();
  app.add_option("--size", o->size, "Render size WxH")->capture_default_str();
  app.add_flag("-q,--quiet", o->quiet, "No progress bars");
  return usage_guard([o]() {
    const tx::RenderOptions ro = render_options("front", o->size);
    BatchOptions batch;
    batch.inputs = {(fs::path(o->data_dir) / "models" / "star.sfl").string()};
    batch.quiet = o->quiet;
    batch.out_dir = o->out_dir;
    batch.stats_path = (fs::path(o->out_dir) / "stats.json").string();
    const fs::path textures = fs::path(o->data_dir) / "textures";
    const std::string earth = (textures / "earth.jpg").string(), grid = (textures / "uv_grid_numbered.png").string();
    check_batch_files(
        batch,
        [o](const std::string&) {
          std::vector<std::string> outputs;
          for (const char* name : {"star.param.sfl", "anchors.json", "star_textured.sfl", "star_front.png", "star_35_20.png"})
            outputs.push_back((fs::path(o->out_dir) / name).string());
          return outputs;
        },
        {earth, grid});
    return run_batch("demo", batch, [o, ro, earth, grid](const std::string& input, ProgressBar& bar,
                                                         nlohmann::json& stats) {
      const fs::path out(o->out_dir);
      // 1. parameterize: pole +Y (up on screen), phi = 0 towards -Z, so the front view shows longitude 0
      auto model = read_model(input, bar);
      ParameterizeCli pc;
      pc.pole = "0,1,0";
      pc.zero = "0,0,-1";
      sm::Parameterization param = parameterize(model, pc, bar, stats);
      param.layout = sm::UvLayout::PhiTheta; // equirectangular earth
      const auto q = measure(model, param, "", bar, stats);
      write_model(model, (out / "star.param.sfl").string(), bar);
      // 2. anchors: a square uv-grid patch (texture 1) around the front (+Z) spike
      tx::AnchorSet anchors;
      const double a = 0.5;
      const std::pair<levelset::Vec3, glm::dvec2> corners[] = {{{-a, a, 1}, {0, 0}},
                                                                {{a, a, 1}, {1, 0}},
                                                                {{a, -a, 1}, {1, 1}},
                                                                {{-a, -a, 1}, {0, 1}}};
      for (const auto& [d, uv] : corners)
        anchors.anchors.push_back({surfel_towards(param, glm::normalize(d)), std::nullopt, 1, uv});
      const std::string anchor_file = (out / "anchors.json").string();
      tx::write_anchors(anchors, anchor_file);
      // 3. map: earth everywhere (default coordinates), the grid on the patch
      MapCli mc;
      mc.textures = {"0=" + earth, "1=" + grid};
      mc.anchors = anchor_file;
      map(model, param, mc.load(), bar, stats);
      const std::string sfl_out = (out / "star_textured.sfl").string();
      write_model(model, sfl_out, bar);
      // 4. render
      render(model, ro, (out / "star_front.png").string(), bar);
      tx::RenderOptions side = ro;
      side.view = levelset::parse_view("35,20");
      render(model, side, (out / "star_35_20.png").string(), bar);
      stats["output"] = sfl_out;
      say(o->quiet, "demo: " + q.summary());
      say(false, "demo: wrote " + (out / "star.param.sfl").string() + ", " + anchor_file + ", " + sfl_out + ", " +
                     (out / "star_front.png").string() + ", " + (out / "star_35_20.png").string() + " and " +
                     (out / "stats.json").string());
    });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(demo, "Texture the bundled star with the earth and render it (the README's main job)",
                  surfeltex::cli::setup);
