// The steps of the pipeline subcommands (see steps.h).
#include "steps.h"

#include "levelset/base/error.h"
#include "levelset/surfels/mesh.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/texturemap/anchors.h"
#include "levelset/texturemap/map.h"
#include "levelset/texturemap/stats_json.h"

#include <cstdio>
#include <iomanip>
#include <optional>
#include <sstream>

namespace surfeltex::cli {

namespace su = levelset::surfels;
namespace sm = levelset::spheremap;
namespace tx = levelset::texturemap;

su::LoadedModel read_model(const std::string& path, ProgressBar& bar) {
  const levelset::StageScope stage(&bar, "read");
  return su::load_model(path);
}

void write_model(const su::LoadedModel& model, const std::string& path, ProgressBar& bar,
                 const su::SaveOptions& options) {
  const levelset::StageScope stage(&bar, "write");
  su::save_model(model, path, options);
}

sm::Parameterization parameterize(su::LoadedModel& model, const ParameterizeCli& cli, ProgressBar& bar,
                                  nlohmann::json& stats) {
  const sm::PipelineOptions given = cli.options();
  sm::PipelineOptions options = given;
  if (given.sphere.pole_automatic()) {
    // The axis of the model as its SFL output stores it (floats, in its sets' coordinates), which
    // is what mapping the written file again finds: the texture lands where it did.
    const su::SurfelCloud stored = su::cloud_from_scene(model.scene);
    options.sphere.pole = sm::automatic_pole(stored.positions, stored.radii);
  }
  sm::ModelParameterization r;
  {
    const levelset::StageScope stage(&bar, "parameterize");
    r = sm::parameterize_model(model.cloud, options, &bar);
  }
  su::store_directions(model.scene, r.param.directions);
  stats["parameterization"] = tx::to_json(r, model.cloud.size(), options.repair_folds);
  report_frame(r.param, given.sphere, stats);
  return r.param;
}

void report_frame(const sm::Parameterization& param, const sm::ParameterizationOptions& options,
                  nlohmann::json& stats) {
  nlohmann::json& p = stats["parameterization"];
  p["pole"] = {param.frame.pole.x, param.frame.pole.y, param.frame.pole.z};
  p["zero"] = {param.frame.zero.x, param.frame.zero.y, param.frame.zero.z};
  p["pole_automatic"] = options.pole_automatic();
  p["zero_automatic"] = options.zero_automatic();
}

std::string frame_summary(const sm::Parameterization& param, const sm::ParameterizationOptions& options) {
  auto axis = [](const levelset::Vec3& v, bool automatic) {
    char text[80];
    std::snprintf(text, sizeof text, "%.3f,%.3f,%.3f", v.x, v.y, v.z);
    return std::string(text) + (automatic ? " (auto)" : "");
  };
  return "pole " + axis(param.frame.pole, options.pole_automatic()) + ", phi = 0 " +
         axis(param.frame.zero, options.zero_automatic());
}

sm::Parameterization stored_or_new_parameterization(su::LoadedModel& model, const ParameterizeCli& cli,
                                                    sm::UvLayout layout, bool quiet, ProgressBar& bar,
                                                    nlohmann::json& stats) {
  if (su::has_directions(model.scene)) {
    sm::ParameterizationOptions frame = cli.options().sphere;
    frame.layout = layout;
    stats["parameterization"]["reused"] = true;
    sm::Parameterization p = sm::parameterization_from_directions(su::stored_directions(model.scene),
                                                                  model.cloud.positions, frame, model.cloud.radii);
    report_frame(p, frame, stats);
    return p;
  }
  if (!quiet && !bar.drawing()) say(false, "note: the model has no stored parameterization; computing one");
  sm::Parameterization p = parameterize(model, cli, bar, stats);
  p.layout = layout;
  stats["parameterization"]["reused"] = false;
  return p;
}

sm::QualityReport measure(const su::LoadedModel& model, const sm::Parameterization& param,
                          const std::string& mesh_path, ProgressBar& bar, nlohmann::json& stats) {
  std::optional<su::TriangleMesh> mesh;
  if (!mesh_path.empty()) mesh = su::read_off(mesh_path);
  const sm::QualityReport q = sm::measure_quality(model.cloud.positions, model.cloud.normals, param.directions,
                                                  mesh ? &*mesh : nullptr, &bar);
  stats["quality"] = tx::to_json(q);
  return q;
}

tx::MapResult map(su::LoadedModel& model, const sm::Parameterization& param, const MappingInputs& inputs,
                  ProgressBar& bar, nlohmann::json& stats) {
  tx::MapOptions options;
  options.patches = inputs.patches;
  tx::MapResult result = tx::map_textures(model.cloud, param, inputs.anchors, inputs.textures, options, &bar);
  tx::store_result(model.scene, result);
  model.cloud.colours = result.colours;
  model.textures = tx::texture_names(inputs.textures);
  stats["mapping"] = tx::to_json(result, inputs.textures);
  return result;
}

void upsample(su::LoadedModel& model, const sm::Parameterization& param, const tx::MapResult& mapping,
              const MappingInputs& inputs, const tx::UpsampleOptions& options, ProgressBar& bar,
              nlohmann::json& stats) {
  if (const std::size_t before = su::inserted_surfel_count(model.scene); before > 0)
    throw levelset::bad_input(std::to_string(before) +
                              " surfels of the model were inserted by an earlier --upsample (FLAGS bit 27); "
                              "upsample the original model instead");
  const tx::UpsampleResult result =
      tx::upsample_surfels(model.cloud, param, mapping.mapping, inputs.textures, options, &bar);
  su::insert_surfels(model.scene, result.inserted);
  model.cloud = su::cloud_from_scene(model.scene);
  stats["upsample"] = tx::to_json(result);
  if (result.capped)
    warn("--upsample auto is capped by --max-surfels " + std::to_string(options.max_surfels) +
         ": the inserted surfels are " + (std::ostringstream() << std::setprecision(3) << result.spacing_scale).str() +
         " texels apart instead of 1");
}

void render(const su::LoadedModel& model, const tx::RenderOptions& options, const std::string& path,
            ProgressBar& bar, const tx::TextureSet* textures) {
  tx::SplatInput in;
  in.positions = &model.cloud.positions;
  in.normals = &model.cloud.normals;
  in.radii = &model.cloud.radii;
  in.colours = &model.cloud.colours;
  std::optional<tx::SurfelTexturing> texturing;
  if (textures != nullptr) {
    texturing = tx::stored_texturing(model, &bar);
    in.texturing = &*texturing;
    in.textures = textures;
  }
  const tx::RgbImage image = tx::render_surfels(in, options, &bar);
  const levelset::StageScope stage(&bar, "write image");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  tx::write_image(image, path);
}

tx::RenderOptions render_options(const std::string& view, const std::string& size) {
  tx::RenderOptions options;
  options.view = levelset::parse_view(view);
  std::tie(options.width, options.height) = levelset::parse_size(size);
  return options;
}

} // namespace surfeltex::cli
