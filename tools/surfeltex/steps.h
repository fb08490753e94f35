#pragma once
/// @file steps.h
/// @brief The steps of the pipeline subcommands, each one library call timed as a stage of
/// the progress bar and reported into the input's stats: read, parameterize, measure, map,
/// render, write.

#include "options.h"
#include "progress.h"

#include "levelset/spheremap/pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/surfels/model.h"
#include "levelset/texturemap/map.h"
#include "levelset/texturemap/render.h"
#include "levelset/texturemap/upsample.h"

#include <nlohmann/json.hpp>

#include <string>

namespace surfeltex::cli {

/// surfels::load_model. Stage "read".
[[nodiscard]] levelset::surfels::LoadedModel read_model(const std::string& path, ProgressBar& bar);
/// surfels::save_model (SFL or PLY by `options`). Stage "write".
void write_model(const levelset::surfels::LoadedModel& model, const std::string& path, ProgressBar& bar,
                 const levelset::surfels::SaveOptions& options = {});

/// spheremap::parameterize_model; the directions stored in the scene, the figures in
/// stats["parameterization"]. Stage "parameterize".
levelset::spheremap::Parameterization parameterize(levelset::surfels::LoadedModel& model, const ParameterizeCli& cli,
                                                   ProgressBar& bar, nlohmann::json& stats);

/// The frame in stats["parameterization"]: "pole", "zero" and whether each was chosen
/// automatically ("pole_automatic", "zero_automatic").
void report_frame(const levelset::spheremap::Parameterization& param,
                  const levelset::spheremap::ParameterizationOptions& options, nlohmann::json& stats);
/// "pole x,y,z (auto), phi = 0 x,y,z (auto)", "(auto)" where chosen automatically.
[[nodiscard]] std::string frame_summary(const levelset::spheremap::Parameterization& param,
                                        const levelset::spheremap::ParameterizationOptions& options);

/// The stored parameterization in the frame of the options, or (with a note) a new one if
/// the model has none.
levelset::spheremap::Parameterization stored_or_new_parameterization(levelset::surfels::LoadedModel& model,
                                                                     const ParameterizeCli& cli,
                                                                     levelset::spheremap::UvLayout layout, bool quiet,
                                                                     ProgressBar& bar, nlohmann::json& stats);

/// spheremap::measure_quality against the model (and --mesh); stats["quality"].
levelset::spheremap::QualityReport measure(const levelset::surfels::LoadedModel& model,
                                           const levelset::spheremap::Parameterization& param,
                                           const std::string& mesh_path, ProgressBar& bar, nlohmann::json& stats);

/// texturemap::map_textures with the textures and anchors of MapCli::load(); the result stored
/// in the scene (and the cloud's colours, the texture file names), stats["mapping"].
levelset::texturemap::MapResult map(levelset::surfels::LoadedModel& model,
                                     const levelset::spheremap::Parameterization& param, const MappingInputs& inputs,
                                     ProgressBar& bar, nlohmann::json& stats);

/// texturemap::upsample_surfels of a mapped model; the inserted surfels stored in the scene and
/// the cloud rebuilt from it, stats["upsample"]; a warning on stderr when the budget capped auto.
/// @throw Error (BadInput) for a model upsampled before (its inserted surfels would be refined again)
void upsample(levelset::surfels::LoadedModel& model, const levelset::spheremap::Parameterization& param,
              const levelset::texturemap::MapResult& mapping, const MappingInputs& inputs,
              const levelset::texturemap::UpsampleOptions& options, ProgressBar& bar,
              nlohmann::json& stats);

/// texturemap::render_surfels of the model with its colours, or with `textures` at their
/// resolution (its stored texturing, texturemap::stored_texturing), written to an image.
/// Stage "render". @throw Error (BadInput) for textures on a model without TEXTURE_UV
void render(const levelset::surfels::LoadedModel& model, const levelset::texturemap::RenderOptions& options,
            const std::string& path, ProgressBar& bar, const levelset::texturemap::TextureSet* textures = nullptr);

/// --view and --size as render options. @throw Error (Usage) if either is malformed
[[nodiscard]] levelset::texturemap::RenderOptions render_options(const std::string& view, const std::string& size);

} // namespace surfeltex::cli
