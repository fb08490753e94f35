// surfeltex quality OUT.sfl... [--mesh M.off] [--json]: quality of the stored parameterization and,
// for a mapped model, the distortion of its texture mapping per texture.
#include "command.h"
#include "steps.h"

#include "levelset/base/error.h"
#include "levelset/spheremap/parameterization.h"
#include "levelset/surfelgraph/surface_check.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/texturemap/stats_json.h"
#include "levelset/texturemap/texture_distortion.h"

#include <cstdio>
#include <memory>
#include <optional>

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
  app.add_option("inputs", o->batch.inputs, "Parameterized SFL file(s)")->required();
  app.add_option("--mesh", o->mesh, "Triangle mesh (.off, same vertex order): flips and distortion")
      ->check(CLI::ExistingFile);
  app.add_option("-j,--jobs", o->batch.jobs, "Inputs processed at the same time")->check(CLI::PositiveNumber);
  app.add_flag("-q,--quiet", o->batch.quiet, "No progress bars");
  app.add_option("--stats", o->batch.stats_path, "Write the figures to this JSON file");
  app.add_flag("--json", o->json, "Print the figures as JSON on stdout");
  app.add_flag("--strict", o->strict,
               "Fail (exit 1) unless the map is one-to-one: every surfel mapped to a direction of its own, "
               "none folded, no triangle flipped or collapsed, and the model one closed genus-0 surface");
  return usage_guard([o]() {
    check_batch_files(
        o->batch, [](const std::string&) { return std::vector<std::string>{}; },
        o->mesh.empty() ? std::vector<std::string>{} : std::vector<std::string>{o->mesh});
    return run_batch("quality", o->batch, [o](const std::string& input, ProgressBar& bar, nlohmann::json& stats) {
      const auto model = read_model(input, bar);
      const auto param = levelset::spheremap::parameterization_from_directions(
          levelset::surfels::stored_directions(model.scene), model.cloud.positions, {}, model.cloud.radii);
      const auto q = measure(model, param, o->mesh, bar, stats);
      std::string texture_summary;
      const auto uv = levelset::surfels::stored_texture_uvs(model.scene);
      const auto ids = levelset::surfels::stored_texture_ids(model.scene);
      if (!uv.empty() && !ids.empty()) { // a mapped model: how its texture mapping distorts, per texture
        const levelset::StageScope stage(&bar, "texture distortion");
        const auto& cloud = model.cloud;
        const auto fans = levelset::surfelgraph::build_surface_fans(cloud.positions, cloud.normals, {}, &bar);
        for (const auto& [id, d] :
             levelset::texturemap::texture_distortion_by_id(fans.consensus, cloud.positions, ids, uv)) {
          stats["quality"]["texture_mapping"][std::to_string(id)] = levelset::texturemap::to_json(d);
          char line[160];
          std::snprintf(line, sizeof line, "; texture %d: angle distortion mean %.2f deg p95 %.2f deg, area mean %.3f",
                        id, d.angle_mean, d.angle_p95, d.area_mean);
          texture_summary += line;
        }
      }
      std::optional<levelset::surfelgraph::SurfaceCheck> surface;
      if (o->strict) {
        const levelset::StageScope stage(&bar, "surface check");
        const auto& cloud = model.cloud;
        surface = levelset::surfelgraph::check_surface(
            levelset::surfelgraph::build_surface_fans(cloud.positions, cloud.normals, {}, &bar), cloud.positions,
            cloud.normals, {}, &bar);
        stats["surface"] = levelset::texturemap::to_json(*surface);
      }
      if (o->json) {
        nlohmann::json j = stats["quality"];
        j["input"] = input;
        say(false, j.dump());
      } else {
        say(false, input + ": " + q.summary() + texture_summary);
      }
      if (surface && !surface->closed_genus0())
        throw levelset::bad_input("quality check failed: not one closed genus-0 surface: " + surface->summary());
      if (o->strict && !q.one_to_one()) throw levelset::bad_input("quality check failed: " + q.summary());
    });
  });
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(quality, "Report the quality of stored parameterizations (folds, flips, distortion)",
                  surfeltex::cli::setup);
