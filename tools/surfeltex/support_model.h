#pragma once
/// @file support_model.h
/// @brief The pipeline stages shared by the subcommands: read a model (SFL, or .xyzn/.ply/.obj/.off
/// via import), parameterize, map textures, measure, render, write; and their CLI options.

#include "levelset/mapping/pipeline.h"
#include "levelset/mapping/quality.h"
#include "levelset/mapping/render.h"
#include "levelset/mapping/surfel_model.h"
#include "levelset/mapping/texture_mapper.h"
#include "levelset/mapping/textures.h"

#include "support_progress.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <sfl/scene.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace surfeltex::cli {

/// A model in memory: the SFL scene (written back with every other value preserved) and its
/// flat surfel arrays.
struct LoadedModel {
  sfl::Scene scene;
  levelset::mapping::SurfelModel surfels;
};

/// Reads an SFL file, or imports .xyzn/.ply/.obj/.off (support_import). Stage "read".
[[nodiscard]] LoadedModel read_model(const std::string& path, ProgressBar& bar);
/// Writes the scene (temporary file + rename). Stage "write".
void write_model(const LoadedModel& model, const std::string& path, ProgressBar& bar);

/// Options of the parameterization (parameterize, run, demo, and map when it must parameterize).
struct ParameterizeCli {
  std::string first = "auto";
  std::string projection = "radial";
  std::vector<double> pole, zero, center;
  std::optional<std::size_t> pole_surfel, zero_surfel;
  int resolution = 0; ///< first-evolution grid cells along the longest axis (0: auto, -1: surfel-radius heuristic)
  int harmonic_resolution = levelset::mapping::HarmonicOptions{}.resolution; ///< --harmonic-resolution
  bool no_repair = false;      ///< --no-repair
  bool no_tutte_fallback = false;    ///< --no-tutte-fallback
  bool no_hierarchical_fallback = false; ///< --no-hierarchical-fallback
  bool no_harmonic_fallback = false; ///< --no-harmonic-fallback
  std::int64_t max_steps = 2000; ///< --max-steps of the first evolution
  std::string mesh; ///< --mesh M.off: quality with triangle flips and distortion

  void add_to(CLI::App& app);
  /// @throw UsageError on malformed vectors
  [[nodiscard]] levelset::mapping::PipelineOptions options() const;
};

/// Options of the texture mapping (map, run).
struct MapCli {
  std::vector<std::string> textures; ///< "ID=IMAGE"
  std::string anchors;
  std::string layout = "theta-phi";
  std::string wrap = "repeat";
  std::string filter = "mipmap";

  void add_to(CLI::App& app);
};

/// First + second evolution; stores NORMAL_INFO_THETA_PHI in the scene; fills stats.
levelset::mapping::Parameterization run_parameterize(LoadedModel& model, const ParameterizeCli& cli,
                                                     ProgressBar& bar, nlohmann::json& stats);

/// The stored parameterization, or a new one (with a note) if the model has none.
levelset::mapping::Parameterization stored_or_new_parameterization(LoadedModel& model, const ParameterizeCli& cli,
                                                                   levelset::mapping::UvLayout layout, bool quiet,
                                                                   ProgressBar& bar, nlohmann::json& stats);

/// Anchors -> triangulation -> (u, v), texture lookups -> TEXTURE_UV, DIFFUSE_COLOR, FLAGS.
void run_map(LoadedModel& model, const levelset::mapping::Parameterization& param, const MapCli& cli,
             ProgressBar& bar, nlohmann::json& stats);

/// Quality of `param` against the model's surfels (and --mesh); adds to stats and returns it.
levelset::mapping::QualityReport run_quality(const LoadedModel& model, const levelset::mapping::Parameterization& param,
                                             const std::string& mesh_path, ProgressBar& bar, nlohmann::json& stats);

/// One-line summary of a quality report.
[[nodiscard]] std::string quality_summary(const levelset::mapping::QualityReport& q);

/// Renders the model's surfels with their diffuse colours to an image file. Stage "render".
void run_render(const LoadedModel& model, const levelset::mapping::RenderOptions& options, const std::string& path,
                ProgressBar& bar);

/// Parses "x,y,z" (or 3 numbers) to a vector. @throw UsageError
[[nodiscard]] levelset::Vec3 to_vec3(const std::vector<double>& v, const std::string& what);

} // namespace surfeltex::cli
