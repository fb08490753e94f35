// The options of the pipeline subcommands (see options.h).
#include "options.h"
#include "finite.h"

#include "levelset/base/error.h"
#include "levelset/texturemap/anchors.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace surfeltex::cli {

namespace sm = levelset::spheremap;
namespace tx = levelset::texturemap;

levelset::Vec3 to_vec3(const std::vector<double>& v, const std::string& what) {
  if (v.size() != 3) throw levelset::usage_error(what + ": expected 3 numbers x,y,z");
  for (const double x : v)
    if (!std::isfinite(x)) throw levelset::usage_error(what + ": the numbers must be finite");
  return {v[0], v[1], v[2]};
}

/// "auto" (nullopt) or x,y,z.
std::optional<levelset::Vec3> axis_or_auto(const std::string& text, const std::string& what) {
  if (text == "auto") return std::nullopt;
  std::vector<double> v;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string part = text.substr(begin, end - begin);
    std::size_t used = 0;
    try {
      v.push_back(std::stod(part, &used));
    } catch (const std::logic_error&) {
      used = 0;
    }
    if (used == 0 || used != part.size()) throw levelset::usage_error(what + ": expected auto or x,y,z, not '" + text + "'");
    if (end == text.size()) break;
    begin = end + 1;
  }
  return to_vec3(v, what);
}

void ParameterizeCli::add_to(CLI::App& app) {
  add_enum_option(app, "--first-evolution", first, sm::first_evolution_names(), "First evolution");
  add_enum_option(app, "--projection", projection, sm::projection_names(), "Second evolution to the sphere");
  app.add_option("--harmonic-resolution", harmonic_resolution,
                 "Harmonic projection: grid cells across the outer sphere's diameter")
      ->check(CLI::Range(8, sm::HarmonicOptions::kMaxResolution))
      ->capture_default_str();
  app.add_option("--pole", pole,
                 "Pole axis (theta = 0) as x,y,z, or auto: the model's longest principal axis (+Z for a round "
                 "model)")
      ->capture_default_str();
  app.add_option("--zero", zero,
                 "phi = 0 direction (the seam) as x,y,z, or auto: towards -Z, the side the front view does not "
                 "see (+X for a pole near Z)")
      ->capture_default_str();
  app.add_option("--pole-surfel", pole_surfel, "Pole axis through this surfel (index)");
  app.add_option("--zero-surfel", zero_surfel, "phi = 0 direction through this surfel (index)");
  app.add_option("--center", center, "Sphere centre x,y,z [default: centroid]")->delimiter(',')->expected(3);
  app.add_option("--resolution", resolution,
                 "First-evolution grid cells along the longest axis (0: auto, 64 or more for dense models "
                 "up to 128; -1: heuristic from the surfel radii, much slower)")
      ->check(CLI::Range(-1, 4096))
      ->capture_default_str();
  app.add_flag("--allow-open", allow_open,
               "Map a model that is not one closed genus-0 surface (several components, handles, holes, "
               "too few surfels, all on a line or plane) instead of refusing it; its map folds or tears");
  app.add_flag("--no-repair", no_repair, "Skip the fold-over repair on the sphere after the projection");
  app.add_flag("--no-tutte-fallback", no_tutte_fallback,
               "Do not try the Tutte embedding when the chosen projection leaves folded surfels");
  app.add_flag("--no-hierarchical-fallback", no_hierarchical_fallback,
               "Do not try the coarse-to-fine embedding when the projections before it leave folded surfels");
  app.add_flag("--no-harmonic-fallback", no_harmonic_fallback,
               "Do not try the harmonic projection when the chosen one leaves folded surfels");
  app.add_option("--max-steps", max_steps,
                 "Step limit of the first evolution (star: stops there, the repair does the rest)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--threads", threads, "Worker threads (0: all); the result does not depend on it")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--mesh", mesh, "Triangle mesh (.off, same vertex order) for flip and distortion figures")
      ->check(CLI::ExistingFile);
}

sm::PipelineOptions ParameterizeCli::options() const {
  sm::PipelineOptions o;
  o.first = sm::first_evolution_from_string(first);
  o.sphere.projection = sm::projection_from_string(projection);
  o.sphere.pole = axis_or_auto(pole, "--pole");
  o.sphere.zero = axis_or_auto(zero, "--zero");
  if (!center.empty()) o.sphere.center = to_vec3(center, "--center");
  o.sphere.pole_surfel = pole_surfel;
  o.sphere.zero_surfel = zero_surfel;
  o.resolution = resolution;
  o.sphere.harmonic.resolution = harmonic_resolution;
  o.max_steps = max_steps;
  o.repair_folds = !no_repair;
  o.allow_open = allow_open;
  auto drop = [&o](bool off, sm::SphereProjection projection) {
    if (off) std::erase(o.fallbacks, projection);
  };
  drop(no_tutte_fallback, sm::SphereProjection::Tutte);
  drop(no_hierarchical_fallback, sm::SphereProjection::Hierarchical);
  drop(no_harmonic_fallback, sm::SphereProjection::Harmonic);
  o.threads = threads;
  return o;
}

void MapCli::add_to(CLI::App& app) {
  add_sources_to(app);
  add_enum_option(app, "--layout", layout, sm::uv_layout_names(), "Default coordinates");
  add_lookup_to(app);
  add_enum_option(app, "--alpha", alpha, tx::alpha_mode_names(), "Alpha channel of the textures");
  app.add_option("--background", background, "Background colour of --alpha background, sRGB R,G,B in [0, 1]")
      ->delimiter(',')
      ->expected(3)
      ->check(CLI::Range(0.0, 1.0) & finite_number())
      ->capture_default_str();
  add_enum_option(app, "--patch-map", patch_map, tx::patch_map_names(),
                  "Where anchored patches take (u, v) from, for every texture [default: each texture's \"patch_map\" "
                  "of the anchor file, else " + std::string(tx::to_string(tx::PatchMapOptions{}.mode)) + "]");
  app.add_option("--upsample", upsample,
                 "Insert surfels where one covers more than about a texel of its texture, so a renderer "
                 "drawing one colour per surfel shows the texture's detail: auto (the default value: one texel "
                 "per inserted surfel) or FACTOR in (1, " +
                     std::to_string(int(tx::kMaxUpsampleFactor)) +
                     "] (surfel spacing / FACTOR, at most one texel); the originals keep their values, the "
                     "inserted ones carry FLAGS bit 27")
      ->expected(0, 1)
      ->default_str("auto");
  app.add_option("--max-surfels", max_surfels,
                 "Budget of --upsample: originals plus inserted surfels (auto widens the spacing to fit, a "
                 "FACTOR that does not fit is refused)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

std::optional<tx::UpsampleOptions> MapCli::upsample_options() const {
  if (upsample.empty()) return std::nullopt;
  return tx::UpsampleOptions{.factor = tx::parse_upsample_factor(upsample), .max_surfels = max_surfels};
}

void MapCli::add_sources_to(CLI::App& app) {
  app.add_option("-t,--texture", textures,
                 "Texture image as ID=IMAGE (ID 0-7), repeatable; without it, the images the anchor file names");
  app.add_option("-a,--anchors", anchors, "Anchor file (JSON, see docs/anchors.md)")->check(CLI::ExistingFile);
}

void MapCli::add_lookup_to(CLI::App& app) {
  add_enum_option(app, "--wrap", wrap, tx::texture_wrap_names(), "Texture wrap mode");
  add_enum_option(app, "--filter", filter, tx::texture_filter_names(), "Texture filter");
  app.add_option("--max-texels", max_texels,
                 "Budget per texture image: width x height x channels its header may declare, checked before "
                 "any pixel is read")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

tx::TextureOptions MapCli::texture_options() const {
  tx::TextureOptions o{tx::texture_wrap_from_string(wrap), tx::texture_filter_from_string(filter), max_texels};
  o.alpha = tx::alpha_mode_from_string(alpha);
  o.background = to_vec3(background, "--background");
  return o;
}

std::map<int, std::string> MapCli::anchor_file_textures() const {
  return anchors.empty() ? std::map<int, std::string>() : tx::read_anchors(anchors).textures;
}

std::vector<std::string> MapCli::files() const {
  std::vector<std::string> paths;
  for (const std::string& t : textures) paths.push_back(tx::parse_texture_argument(t).second);
  if (!anchors.empty()) {
    paths.push_back(anchors);
    if (textures.empty())
      for (const auto& [id, image] : anchor_file_textures()) paths.push_back(image);
  }
  return paths;
}

MappingInputs MapCli::load() const {
  MappingInputs inputs{tx::TextureSet(texture_options()), {}, {}};
  for (const std::string& t : textures) {
    const auto [id, image] = tx::parse_texture_argument(t);
    inputs.textures.load(id, image);
  }
  if (!anchors.empty()) inputs.anchors = tx::read_anchors(anchors);
  if (textures.empty()) // the command line wins; else the images of the project file
    for (const auto& [id, image] : inputs.anchors.textures) inputs.textures.load(id, image);
  if (!patch_map.empty()) inputs.patches.per_texture.fill(tx::patch_map_from_string(patch_map));
  return inputs;
}

void OutputFormatCli::add_to(CLI::App& app) {
  add_enum_option(app, "--format", format, levelset::surfels::model_format_names(), "Output format");
  app.add_flag("--ascii", ascii, "Write a PLY output as text (default: binary little-endian)");
}

levelset::surfels::SaveOptions OutputFormatCli::save_options() const {
  return {.format = levelset::surfels::model_format_from_string(format),
          .encoding = ascii ? levelset::surfels::PlyEncoding::Ascii : levelset::surfels::PlyEncoding::Binary};
}

std::string OutputFormatCli::output_for(const BatchOptions& batch, const std::string& input,
                                        const std::string& sfl_suffix) const {
  std::string suffix = sfl_suffix;
  if (save_options().format == levelset::surfels::ModelFormat::Ply && suffix.ends_with(".sfl"))
    suffix.replace(suffix.size() - 4, 4, ".ply");
  return batch.output_for(input, suffix);
}

void PipelineCli::add_to(CLI::App& app, const std::string& output_help, bool mapping) {
  with_map = mapping;
  batch.add_to(app, output_help);
  output.add_to(app);
  if (mapping) map.add_to(app);
  param.add_to(app);
}

std::vector<std::string> PipelineCli::read_also() const {
  std::vector<std::string> files = with_map ? map.files() : std::vector<std::string>{};
  if (!param.mesh.empty()) files.push_back(param.mesh);
  return files;
}

void PipelineCli::require_textures(const std::string& command) const {
  if (with_map && map.textures.empty() && map.anchor_file_textures().empty())
    throw levelset::usage_error(command + ": give at least one --texture ID=IMAGE (or an --anchors file naming textures)");
}

} // namespace surfeltex::cli
