#pragma once
/// @file options.h
/// @brief The options of the pipeline subcommands (parameterize, map, run, demo), registered in
/// one place. Every choice (--first-evolution, --projection, --layout, --wrap, --filter) is
/// spelt and explained by the library's enum tables, as the viewer's panel shows them.

#include "batch.h"

#include "levelset/base/enum_names.h"
#include "levelset/spheremap/pipeline.h"
#include "levelset/texturemap/anchors.h"
#include "levelset/texturemap/patch_map.h"
#include "levelset/surfels/model.h"
#include "levelset/texturemap/textures.h"
#include "levelset/texturemap/upsample.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace surfeltex::cli {

/// Adds `--name` taking one of the table's spellings, its help the header followed by every
/// spelling with its description.
template <typename E>
CLI::Option* add_enum_option(CLI::App& app, const std::string& name, std::string& value,
                             std::span<const levelset::EnumName<E>> table, const std::string& header) {
  std::vector<std::string> names;
  std::string help = header + ":";
  for (const levelset::EnumName<E>& entry : table) {
    names.emplace_back(entry.name);
    help += " " + std::string(entry.name) + " (" + std::string(entry.description) + ");";
  }
  help.back() = '.';
  return app.add_option(name, value, help)->check(CLI::IsMember(names))->capture_default_str();
}

/// Options of the parameterization (parameterize, run, demo, and map when it must parameterize).
struct ParameterizeCli {
  std::string first = "auto";
  std::string projection = "radial";
  std::string pole = "auto", zero = "auto"; ///< "auto" or x,y,z
  std::vector<double> center;
  std::optional<std::size_t> pole_surfel, zero_surfel;
  int resolution = 0; ///< first-evolution grid cells along the longest axis (0: auto, -1: surfel-radius heuristic)
  int harmonic_resolution = levelset::spheremap::HarmonicOptions{}.resolution;
  bool no_repair = false;
  bool allow_open = false; ///< --allow-open: map a model that is not one closed genus-0 surface
  bool no_tutte_fallback = false;
  bool no_hierarchical_fallback = false;
  bool no_harmonic_fallback = false;
  std::int64_t max_steps = 2000;
  int threads = 0;  ///< --threads (0: all); the result is the same for every count
  std::string mesh; ///< --mesh M.off: quality with triangle flips and distortion

  void add_to(CLI::App& app);
  /// @throw Error (Usage) on malformed or non-finite vectors (checked before any input is read)
  [[nodiscard]] levelset::spheremap::PipelineOptions options() const;
};

/// What the mapping reads besides the model, loaded once before a batch starts.
struct MappingInputs {
  levelset::texturemap::TextureSet textures;
  levelset::texturemap::AnchorSet anchors;
  levelset::texturemap::PatchMapOptions patches; ///< --patch-map for every texture, when given
};

/// Options of the texture mapping (map, run).
struct MapCli {
  std::vector<std::string> textures; ///< "ID=IMAGE"
  std::string anchors;
  std::string layout = "theta-phi";
  std::string wrap = "repeat";
  std::string filter = "mipmap";
  std::uint64_t max_texels = levelset::texturemap::kDefaultMaxTexels;
  std::string alpha = "premultiplied";
  std::vector<double> background{1.0, 1.0, 1.0}; ///< --background R,G,B of --alpha background
  std::string patch_map; ///< --patch-map; "": each texture's from the anchor file, else the library's default
  std::string upsample; ///< --upsample FACTOR|auto ("" : off)
  std::size_t max_surfels = levelset::texturemap::kDefaultMaxUpsampledSurfels;

  void add_to(CLI::App& app);
  /// Only --texture and --anchors: where the images come from.
  void add_sources_to(CLI::App& app);
  /// Only --wrap, --filter and --max-texels: how the images are looked up.
  void add_lookup_to(CLI::App& app);
  /// The options of --upsample, none without it. @throw Error (Usage) for a malformed FACTOR
  [[nodiscard]] std::optional<levelset::texturemap::UpsampleOptions> upsample_options() const;
  [[nodiscard]] levelset::texturemap::TextureOptions texture_options() const;
  /// The images the --anchors file names per ID (its "textures"), none without one.
  [[nodiscard]] std::map<int, std::string> anchor_file_textures() const;
  /// The image files of --texture (else those the anchor file names) and the anchor file. @throw Error (Usage) for a malformed ID=IMAGE
  [[nodiscard]] std::vector<std::string> files() const;
  /// The textures of --texture, else those the anchor file names (each decoded once, within
  /// --max-texels), and the anchors.
  /// @throw Error (Usage) for a malformed ID=IMAGE, (BadInput) naming a file that cannot be read
  [[nodiscard]] MappingInputs load() const;
};

/// --format and --ascii: the file format of the output model.
struct OutputFormatCli {
  std::string format = "auto";
  bool ascii = false;

  void add_to(CLI::App& app);
  [[nodiscard]] levelset::surfels::SaveOptions save_options() const;
  /// BatchOptions::output_for, the default name's `.sfl` suffix made `.ply` with --format ply.
  [[nodiscard]] std::string output_for(const BatchOptions& batch, const std::string& input,
                                       const std::string& sfl_suffix) const;
};

struct PipelineCli {
  BatchOptions batch;
  OutputFormatCli output;
  ParameterizeCli param;
  MapCli map;
  bool with_map = false;

  /// Adds the batch options (`output_help` for -o), the mapping options if `mapping`, then
  /// the parameterization options to `app`.
  void add_to(CLI::App& app, const std::string& output_help, bool mapping);
  /// @throw Error (Usage) naming `command` if the mapping options are on and neither --texture
  /// nor the --anchors file gives a texture
  void require_textures(const std::string& command) const;
  /// The files read besides the inputs: textures and anchors (when mapping), --mesh.
  [[nodiscard]] std::vector<std::string> read_also() const;
};

/// Three finite numbers x,y,z as a vector. @throw Error (Usage) naming `what`
[[nodiscard]] levelset::Vec3 to_vec3(const std::vector<double>& v, const std::string& what);

} // namespace surfeltex::cli
