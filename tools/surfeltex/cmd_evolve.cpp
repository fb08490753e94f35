// surfeltex evolve IN.sfl -o OUT.sfl: the first evolution alone. Every surfel is moved to
// its tracked position on the evolved surface (normal updated); nothing else changes.
#include "command.h"
#include "finite.h"
#include "progress.h"

#include "levelset/base/atomic_file.h"
#include "levelset/base/error.h"
#include "levelset/surfels/file_gate.h"
#include "levelset/base/parallel.h"
#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/numerics/evolved_state.h"
#include "levelset/surfels/sfl_bridge.h"
#include "levelset/texturemap/stats_json.h"

#include <nlohmann/json.hpp>
#include <sfl/io.h>

#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace surfeltex::cli {
namespace {

using levelset::Vec3;

struct EvolveCli {
  std::string input, output;
  std::string motion = "curvature";
  std::optional<double> speed, b;
  std::vector<double> velocity;
  std::optional<double> time;
  std::optional<std::int64_t> steps;
  std::string until;
  std::string accuracy = "high";
  std::optional<double> voxel_size;
  std::optional<int> resolution;
  double cfl = 0.5;
  std::optional<int> reinit_every;
  std::optional<double> band;
  std::string curvature_speed = "auto";
  int threads = 0;
  std::int64_t max_steps = 20000;
  bool no_topology = false;
  bool quiet = false;
  std::string stats, state, tracked_text, slice_csv;
  int slice_axis = 2;
  std::optional<int> slice_index;
};

/// Writes what `fill` prints through an AtomicFile.
void write_text_file(const std::string& path, const std::function<void(std::ostream&)>& fill) {
  std::ostringstream text;
  fill(text);
  levelset::write_file_atomically(path, text.str());
}

levelset::numerics::EvolveOptions options_from(const EvolveCli& c) {
  levelset::numerics::EvolveOptions o;
  levelset::numerics::Motion& m = o.evolution.motion;
  m = levelset::numerics::Motion{};
  if (c.motion == "curvature") {
    m.curvature_coefficient = c.b.value_or(1.0);
    m.normal_speed = c.speed.value_or(0.0);
  } else if (c.motion == "normal") {
    m.normal_speed = c.speed.value_or(1.0);
    m.curvature_coefficient = c.b.value_or(0.0);
  } else { // convection with a constant velocity (plus optional normal / curvature terms)
    if (c.velocity.size() != 3) throw levelset::usage_error("--motion convection needs --velocity VX VY VZ");
    const Vec3 v(c.velocity[0], c.velocity[1], c.velocity[2]);
    m.velocity = [v](const Vec3&, double) { return v; };
    m.normal_speed = c.speed.value_or(0.0);
    m.curvature_coefficient = c.b.value_or(0.0);
  }
  if (m.curvature_coefficient < 0.0) throw levelset::usage_error("--b must be >= 0");
  o.evolution.accuracy = levelset::numerics::accuracy_from_string(c.accuracy);
  o.evolution.cfl = c.cfl;
  if (c.reinit_every) o.evolution.reinit_every = *c.reinit_every;
  o.evolution.curvature_speed = levelset::numerics::curvature_speed_from_string(c.curvature_speed);
  const bool curvature_only = !m.has_convection() && m.normal_speed == 0.0 && m.curvature_coefficient > 0.0;
  // auto: the extension for curvature motion without topology preservation (as the library's Auto)
  if (o.evolution.curvature_speed == levelset::numerics::CurvatureSpeed::Auto)
    o.evolution.curvature_speed =
        curvature_only && c.no_topology ? levelset::numerics::CurvatureSpeed::Extension : levelset::numerics::CurvatureSpeed::Node;
  if (o.evolution.curvature_speed == levelset::numerics::CurvatureSpeed::Extension) {
    if (!curvature_only) throw levelset::usage_error("--curvature-speed extension needs --motion curvature with no --speed");
    // its curvature nodes need a band half-width >= 4; 5 lets the front move ~1.8 voxels
    // between reinitialisations (docs/numerics.md)
    o.band_half_width = 5.0;
  }
  if (c.band) {
    const double least =
        o.evolution.curvature_speed == levelset::numerics::CurvatureSpeed::Extension ? levelset::numerics::kExtensionMinHalfWidth : 3.0;
    if (*c.band < least)
      throw levelset::usage_error("--band must be >= " + std::to_string(int(least)) + " voxels with --curvature-speed " +
                         levelset::numerics::to_string(o.evolution.curvature_speed));
    o.band_half_width = *c.band;
  }
  o.evolution.threads = c.threads;
  o.evolution.preserve_topology = !c.no_topology;
  if (c.voxel_size) o.grid.voxel_size = *c.voxel_size;
  if (c.resolution) o.grid.resolution = *c.resolution;
  o.max_steps = c.max_steps;
  if (c.time) {
    o.stop = levelset::numerics::StopCriterion::Time;
    o.stop_time = *c.time;
  } else if (c.steps) {
    o.stop = levelset::numerics::StopCriterion::Steps;
    o.stop_steps = *c.steps;
  } else if (!c.until.empty()) {
    o.stop = levelset::numerics::stop_criterion_from_string(c.until);
  } else if (c.motion == "curvature") {
    o.stop = levelset::numerics::StopCriterion::NonnegativeCurvature;
  } else {
    throw levelset::usage_error("--motion " + c.motion + " needs --time, --steps or --until");
  }
  return o;
}

nlohmann::json stats_json(const levelset::numerics::EvolveStats& s, const EvolveCli& c, levelset::numerics::CurvatureSpeed curvature_speed,
                          bool resumed) {
  nlohmann::json j = levelset::texturemap::to_json(s);
  j["input"] = c.input;
  j["output"] = c.output;
  j["cpu_seconds_evolve"] = s.cpu_seconds_evolve;
  j["curvature_speed"] = levelset::numerics::to_string(curvature_speed);
  j["resumed_from_state"] = resumed;
  j["threads"] = levelset::thread_count();
  return j;
}

/// The output gate over -o, --stats, --state, --tracked-text and --slice-csv. The state file
/// may be read and written again; it must not be the input or another output.
void check_files(const EvolveCli& c) {
  const std::filesystem::path inputs[] = {c.input};
  std::vector<std::filesystem::path> outputs{c.output};
  for (const std::string* path : {&c.stats, &c.state, &c.tracked_text, &c.slice_csv})
    if (!path->empty()) outputs.emplace_back(*path);
  levelset::surfels::check_outputs(inputs, outputs);
}

int run(const EvolveCli& c) {
  levelset::numerics::EvolveOptions options;
  try {
    options = options_from(c);
    check_files(c);
  } catch (const levelset::Error& e) {
    if (e.kind() != levelset::ErrorKind::Usage) throw;
    std::cerr << "surfeltex evolve: " << e.what() << "\nRun with --help for more information.\n";
    return 2;
  }
  SigintGuard sigint;
  ProgressBar bar(std::filesystem::path(c.input).filename().string(), c.quiet);
  options.interrupter = &bar;

  sfl::Scene scene = sfl::read_file(c.input);
  const levelset::surfels::SurfelCloud surfels = levelset::surfels::cloud_from_scene(scene);
  const std::uint64_t fingerprint = levelset::numerics::input_fingerprint(surfels.positions);

  levelset::numerics::EvolveResult result;
  bool resumed = false;
  if (!c.state.empty() && std::filesystem::exists(c.state)) {
    levelset::numerics::EvolvedState state = levelset::numerics::load_state(c.state);
    if (state.input_fingerprint != fingerprint || state.surfels.size() != surfels.positions.size())
      throw levelset::bad_input(c.state + ": the state belongs to another input (surfels differ from " + c.input +
                               "); delete it to evolve again");
    // --curvature-speed auto continues a state of the node scheme's 3-voxel band on the node scheme
    if (c.curvature_speed == "auto" && state.level_set->half_width() < options.band_half_width)
      options.evolution.curvature_speed = levelset::numerics::CurvatureSpeed::Node;
    if (options.evolution.curvature_speed == levelset::numerics::CurvatureSpeed::Extension &&
        state.level_set->half_width() < options.band_half_width)
      throw levelset::bad_input(
          c.state + ": the state's band is " + std::to_string(int(state.level_set->half_width())) +
          " voxels wide, --curvature-speed extension needs " +
          std::to_string(int(options.band_half_width)) + "; delete it to evolve again");
    try {
      result = levelset::numerics::continue_evolution(std::move(*state.level_set), std::move(state.surfels),
                                                      state.steps, state.time, options);
    } catch (const levelset::numerics::FrontAtBoundary& e) {
      throw levelset::bad_input(e.message() + " (the grid of a state file does not grow)", {.file = c.state});
    }
    resumed = true;
  } else {
    try {
      result = levelset::numerics::evolve_surfels(surfels.positions, surfels.normals, surfels.radii, options);
    } catch (const levelset::numerics::FrontAtBoundary& e) {
      // The grid is sized from --time or --steps; an --until run cannot know how far it goes.
      using levelset::numerics::StopCriterion;
      const bool sized = options.stop == StopCriterion::Time || options.stop == StopCriterion::Steps;
      throw levelset::bad_input(e.message() + (sized ? "" : " (give --time or --steps: the grid is sized from them)"),
                                {.file = c.input});
    }
  }
  // A run that ends without its criterion still writes the output (the last state) and
  // exits 0; the warning and STATS.json (stop_reached, stop_reason) say why.
  if (!result.stats.stop_reached) {
    const levelset::numerics::EvolveStats& st = result.stats;
    const double h = st.grid.spacing;
    if (st.stop_reason == "topology-pinned")
      std::cerr << "surfeltex: warning: " << c.input << ": the flow is pinned by the topology constraint after "
                << st.steps << " steps (min curvature " << st.min_curvature * h << "/h at " << st.negative_surfels
                << " surfel(s) below the tolerance, next to nodes whose sign change would change the topology); "
                << "the output is the end state of the topology-preserving flow, not " << c.until << "\n";
    else
      std::cerr << "surfeltex: warning: " << c.input << ": " << (c.until.empty() ? "the stop criterion" : c.until)
                << " not reached within --max-steps " << c.max_steps << " (min curvature " << st.min_curvature * h
                << "/h, star fraction " << st.star_fraction << "); the output is the state after " << st.steps
                << " steps\n";
  }

  levelset::surfels::store_surfels(scene, result.positions, result.normals);
  sfl::write_file(c.output, scene);
  if (!c.state.empty()) levelset::numerics::save_state(c.state, levelset::numerics::state_from_result(result, fingerprint));
  if (!c.tracked_text.empty())
    write_text_file(c.tracked_text, [&](std::ostream& out) {
      levelset::numerics::write_tracked_text(out, result.surfels, result.curvatures);
    });
  if (!c.slice_csv.empty()) {
    const levelset::numerics::GridGeometry& g = result.level_set->geometry();
    if (c.slice_axis < 0 || c.slice_axis > 2) throw levelset::usage_error(c.slice_csv + ": --slice-axis must be 0, 1 or 2");
    const int index = c.slice_index.value_or(g.dims[c.slice_axis] / 2);
    if (index < 0 || index >= g.dims[c.slice_axis])
      throw levelset::usage_error(c.slice_csv + ": --slice-index " + std::to_string(index) + " is outside the grid");
    write_text_file(c.slice_csv, [&](std::ostream& out) { result.level_set->write_slice_csv(out, c.slice_axis, index); });
  }
  if (!c.stats.empty())
    write_text_file(c.stats, [&](std::ostream& out) { out << stats_json(result.stats, c, options.evolution.curvature_speed, resumed).dump(2) << "\n"; });
  if (!c.quiet)
    std::cerr << c.input << " -> " << c.output << ": " << result.stats.steps << " steps, t = " << result.stats.time
              << ", grid " << result.stats.grid.dims.x << "x" << result.stats.grid.dims.y << "x"
              << result.stats.grid.dims.z << " (h = " << result.stats.grid.spacing << ", "
              << result.stats.spacing_source << "), " << result.stats.seconds_evolve << " s, "
              << result.stats.stop_reason
              << (resumed ? " (from state)" : "") << "\n";
  return 0;
}

Runner setup(CLI::App& app) {
  auto c = std::make_shared<EvolveCli>();
  app.add_option("input", c->input, "Input SFL file")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--output", c->output, "Output SFL: the input with every surfel on the evolved surface")
      ->required();
  app.add_option("--motion", c->motion, "Motion: curvature (speed -b kappa + a), normal (speed a), "
                                        "convection (constant --velocity)")
      ->check(CLI::IsMember({"curvature", "normal", "convection"}));
  app.add_option("--speed", c->speed, "Normal speed a (normal motion default 1)")->check(finite_number());
  app.add_option("--b", c->b, "Curvature coefficient b >= 0 (curvature motion default 1)")->check(finite_number());
  app.add_option("--velocity", c->velocity, "Convection velocity VX VY VZ")->expected(3)->check(finite_number());
  auto* t = app.add_option("--time", c->time, "Stop at time T")->check(CLI::NonNegativeNumber & finite_number());
  auto* s = app.add_option("--steps", c->steps, "Stop after N steps")->check(CLI::NonNegativeNumber);
  auto* u = app.add_option("--until", c->until, "Stop when the surface is: nonnegative-curvature | star-shaped")
                ->check(CLI::IsMember({"nonnegative-curvature", "star-shaped"}));
  t->excludes(s)->excludes(u);
  s->excludes(u);
  std::vector<std::string> accuracies;
  std::string accuracy_help = "Accuracy of the hyperbolic terms:";
  for (const levelset::numerics::Accuracy a : {levelset::numerics::Accuracy::Low, levelset::numerics::Accuracy::Medium, levelset::numerics::Accuracy::High,
                                     levelset::numerics::Accuracy::VeryHigh}) {
    accuracies.emplace_back(levelset::numerics::to_string(a));
    accuracy_help += " " + accuracies.back() + " (" + levelset::numerics::display_name(a) + ");";
  }
  accuracy_help.back() = '.';
  app.add_option("--accuracy", c->accuracy, accuracy_help)->check(CLI::IsMember(accuracies))->capture_default_str();
  auto* vs = app.add_option("--voxel-size", c->voxel_size, "Grid spacing h")->check(CLI::PositiveNumber & finite_number());
  auto* res = app.add_option("--resolution", c->resolution, "Cells along the longest bounding-box axis")
                  ->check(CLI::PositiveNumber);
  vs->excludes(res);
  app.add_option("--cfl", c->cfl, "CFL number [0.5]")->check(CLI::Range(1e-3, 1.0) & finite_number());
  app.add_option("--reinit-every", c->reinit_every,
                 "Reinitialise the whole band every N steps (0: only the blocks whose front may have moved a "
                 "voxel, when it has) [0]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--band", c->band,
                 "Band half-width in voxels [3; 5 with the extension]. With 6 and --reinit-every 5 the node scheme "
                 "is second order, on twice the voxels (docs/numerics.md)")
      ->check(CLI::Range(levelset::numerics::kMinBandHalfWidth, levelset::numerics::kMaxBandHalfWidth) &
              finite_number());
  app.add_option("--curvature-speed", c->curvature_speed,
                 "auto (extension for curvature motion alone with --no-topology, else node) | node (each band "
                 "node's own curvature, "
                 "3-voxel band) | extension (the front's curvature at the node's closest point: second order, "
                 "5-voxel band, curvature motion only) [auto]")
      ->check(CLI::IsMember({"auto", "node", "extension"}));
  app.add_option("--threads", c->threads, "Worker threads [all]")->check(CLI::NonNegativeNumber);
  app.add_option("--max-steps", c->max_steps, "Give up an --until run after N steps [20000]")
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-topology", c->no_topology, "Do not preserve the topology (the neck of a dumbbell may pinch)");
  app.add_option("--stats", c->stats, "Write figures of the run as JSON");
  app.add_option("--state", c->state, "Evolved state file: loaded if it exists (no new evolution), else written");
  app.add_option("--tracked-text", c->tracked_text, "Write the tracked surfels as text (for plotting)");
  app.add_option("--slice-csv", c->slice_csv, "Write phi on a grid plane as CSV (for plotting)");
  app.add_option("--slice-axis", c->slice_axis, "Axis of the slice plane: 0, 1 or 2 [2]")->check(CLI::Range(0, 2));
  app.add_option("--slice-index", c->slice_index, "Node index of the slice plane [middle]");
  app.add_flag("-q,--quiet", c->quiet, "No progress bar, no summary");
  return [c]() { return run(*c); };
}

} // namespace
} // namespace surfeltex::cli

SURFELTEX_COMMAND(evolve, "Evolve the surfels' level set (curvature / normal / convection) and move every surfel "
                          "onto the evolved surface",
                  surfeltex::cli::setup);
