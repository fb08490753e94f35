// surfeltex evolve IN.sfl -o OUT.sfl: the first evolution alone. Every surfel is moved to
// its tracked position on the evolved surface (normal updated); nothing else changes.
#include "command.h"
#include "support_progress.h"

#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/numerics/evolved_state.h"
#include "levelset/surfels/neighbor_query.h"
#include "levelset/base/parallel.h"

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>
#include <sfl/sfl.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace surfeltex::cli {
namespace {

using levelset::Vec3;

/// Thrown for option combinations CLI11 cannot express; exit code 2.
struct UsageProblem : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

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

/// object -> world matrix of a set (row-major in SFL) as a glm column-major matrix.
glm::dmat4 world_matrix(const sfl::SurfelSet& set) {
  const sfl::Mat4f m = set.transform_or_identity();
  glm::dmat4 out(1.0);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[c][r] = double(m[std::size_t(r * 4 + c)]);
  return out;
}

struct Surfels {
  std::vector<Vec3> positions, normals;
  std::vector<double> radii;
};

/// All surfels of every set's default resolution, in set order, in world coordinates.
Surfels surfels_of(const sfl::Scene& scene, const std::string& file) {
  Surfels s;
  bool all_radii = true;
  for (const sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty()) continue;
    const sfl::Resolution& r = set.default_resolution();
    if (r.empty()) continue;
    if (!r.has(sfl::Property::Position) || !r.has(sfl::Property::Normal))
      throw std::runtime_error(file + ": a surfel set has no positions or normals");
    const glm::dmat4 m = world_matrix(set);
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(m)));
    const auto p = r.positions();
    const auto n = r.normals();
    const auto radii = r.radii();
    all_radii = all_radii && radii.size() == p.size();
    const double scale = std::cbrt(std::abs(glm::determinant(glm::dmat3(m))));
    for (std::size_t i = 0; i < p.size(); ++i) {
      s.positions.push_back(Vec3(m * glm::dvec4(p[i].x, p[i].y, p[i].z, 1.0)));
      s.normals.push_back(normal_matrix * Vec3(n[i].x, n[i].y, n[i].z));
      if (radii.size() == p.size()) s.radii.push_back(double(radii[i]) * scale);
    }
  }
  if (s.positions.empty()) throw std::runtime_error(file + ": no surfels");
  if (!all_radii) { // 0.8 x the distance to the 8th nearest other surfel
    const levelset::NeighborQuery query(s.positions);
    s.radii.resize(s.positions.size());
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
      const auto found = query.knn(s.positions[i], 9);
      s.radii[i] = 0.8 * std::sqrt(found.back().distance_squared);
      if (!(s.radii[i] > 0.0)) s.radii[i] = 1e-6;
    }
  }
  return s;
}

/// Writes tracked world positions / normals back into the scene's object coordinates.
void store_surfels(sfl::Scene& scene, const std::vector<Vec3>& positions, const std::vector<Vec3>& normals) {
  std::size_t next = 0;
  for (sfl::SurfelSet& set : scene.sets) {
    if (set.resolutions().empty()) continue;
    sfl::Resolution& r = set.mutable_default_resolution();
    if (r.empty()) continue;
    const glm::dmat4 m = world_matrix(set);
    const glm::dmat4 inverse = glm::inverse(m);
    const glm::dmat3 to_object_normal = glm::transpose(glm::dmat3(m)); // inverse of the inverse transpose
    auto p = r.mutable_positions();
    auto n = r.mutable_normals();
    for (std::size_t i = 0; i < p.size(); ++i, ++next) {
      const Vec3 q = Vec3(inverse * glm::dvec4(positions[next], 1.0));
      Vec3 nn = to_object_normal * normals[next];
      const double len = glm::length(nn);
      if (len > 0.0) nn /= len;
      p[i] = sfl::Vec3f{float(q.x), float(q.y), float(q.z)};
      n[i] = sfl::Vec3f{float(nn.x), float(nn.y), float(nn.z)};
    }
  }
}

void write_text_file(const std::string& path, const std::function<void(std::ostream&)>& fill) {
  const std::filesystem::path target(path);
  std::filesystem::path tmp = target;
  tmp += ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path + ": cannot create");
    fill(out);
    out.close();
    if (!out) throw std::runtime_error(path + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) throw std::runtime_error(path + ": cannot rename the temporary file: " + ec.message());
}

levelset::EvolveOptions options_from(const EvolveCli& c) {
  levelset::EvolveOptions o;
  levelset::Motion& m = o.evolution.motion;
  m = levelset::Motion{};
  if (c.motion == "curvature") {
    m.curvature_coefficient = c.b.value_or(1.0);
    m.normal_speed = c.speed.value_or(0.0);
  } else if (c.motion == "normal") {
    m.normal_speed = c.speed.value_or(1.0);
    m.curvature_coefficient = c.b.value_or(0.0);
  } else { // convection with a constant velocity (plus optional normal / curvature terms)
    if (c.velocity.size() != 3) throw UsageProblem("--motion convection needs --velocity VX VY VZ");
    const Vec3 v(c.velocity[0], c.velocity[1], c.velocity[2]);
    m.velocity = [v](const Vec3&, double) { return v; };
    m.normal_speed = c.speed.value_or(0.0);
    m.curvature_coefficient = c.b.value_or(0.0);
  }
  if (m.curvature_coefficient < 0.0) throw UsageProblem("--b must be >= 0");
  const std::string acc = c.accuracy == "veryhigh" ? "very-high" : c.accuracy;
  o.evolution.accuracy = levelset::accuracy_from_string(acc);
  o.evolution.cfl = c.cfl;
  if (c.reinit_every) o.evolution.reinit_every = *c.reinit_every;
  o.evolution.curvature_speed = levelset::curvature_speed_from_string(c.curvature_speed);
  const bool curvature_only = !m.has_convection() && m.normal_speed == 0.0 && m.curvature_coefficient > 0.0;
  // auto: the extension for curvature motion without topology preservation (as the library's Auto)
  if (o.evolution.curvature_speed == levelset::CurvatureSpeed::Auto)
    o.evolution.curvature_speed =
        curvature_only && c.no_topology ? levelset::CurvatureSpeed::Extension : levelset::CurvatureSpeed::Node;
  if (o.evolution.curvature_speed == levelset::CurvatureSpeed::Extension) {
    if (!curvature_only) throw UsageProblem("--curvature-speed extension needs --motion curvature with no --speed");
    // its curvature nodes need a band half-width >= 4; 5 lets the front move ~1.8 voxels
    // between reinitialisations (docs/numerics.md)
    o.band_half_width = 5.0;
  }
  if (c.band) {
    const double least =
        o.evolution.curvature_speed == levelset::CurvatureSpeed::Extension ? levelset::kExtensionMinHalfWidth : 3.0;
    if (*c.band < least)
      throw UsageProblem("--band must be >= " + std::to_string(int(least)) + " voxels with --curvature-speed " +
                         levelset::to_string(o.evolution.curvature_speed));
    o.band_half_width = *c.band;
  }
  o.evolution.threads = c.threads;
  o.evolution.preserve_topology = !c.no_topology;
  if (c.voxel_size) o.grid.voxel_size = *c.voxel_size;
  if (c.resolution) o.grid.resolution = *c.resolution;
  o.max_steps = c.max_steps;
  if (c.time) {
    o.stop = levelset::StopCriterion::Time;
    o.stop_time = *c.time;
  } else if (c.steps) {
    o.stop = levelset::StopCriterion::Steps;
    o.stop_steps = *c.steps;
  } else if (!c.until.empty()) {
    o.stop = levelset::stop_criterion_from_string(c.until);
  } else if (c.motion == "curvature") {
    o.stop = levelset::StopCriterion::NonnegativeCurvature;
  } else {
    throw UsageProblem("--motion " + c.motion + " needs --time, --steps or --until");
  }
  return o;
}

nlohmann::json stats_json(const levelset::EvolveStats& s, const EvolveCli& c, levelset::CurvatureSpeed curvature_speed,
                          bool resumed) {
  nlohmann::json j;
  j["input"] = c.input;
  j["output"] = c.output;
  j["steps"] = s.steps;
  j["time"] = s.time;
  j["dt_last"] = s.dt_last;
  j["grid"] = {{"origin", {s.grid.origin.x, s.grid.origin.y, s.grid.origin.z}},
               {"spacing", s.grid.spacing},
               {"dims", {s.grid.dims.x, s.grid.dims.y, s.grid.dims.z}},
               {"spacing_source", s.spacing_source}};
  j["active_voxels_mean"] = s.active_voxels_mean;
  j["seconds_sdf"] = s.seconds_sdf;
  j["seconds_evolve"] = s.seconds_evolve;
  j["ns_per_voxel_step"] = s.ns_per_voxel_step;
  j["surfels_in"] = s.surfels_in;
  j["surfels_out"] = s.surfels_out;
  j["peak_rss_mb"] = s.peak_rss_mb;
  j["stop_reached"] = s.stop_reached;
  j["stop_reason"] = s.stop_reason;
  j["negative_surfels"] = s.negative_surfels;
  j["min_curvature"] = s.min_curvature;
  j["star_fraction"] = s.star_fraction;
  j["max_residual_voxels"] = s.max_residual;
  j["unconverged"] = s.unconverged;
  j["coincident_pairs"] = s.coincident_pairs;
  j["separated_pairs"] = s.separated_pairs;
  j["reseated_surfels"] = s.reseated_surfels;
  j["repaired_normals"] = s.repaired_normals;
  j["topology_rejections"] = s.topology_rejections;
  j["reinitializations"] = s.reinitializations;
  j["curvature_speed"] = levelset::to_string(curvature_speed);
  j["resumed_from_state"] = resumed;
  j["threads"] = levelset::thread_count();
  return j;
}

int run(const EvolveCli& c) {
  levelset::EvolveOptions options;
  try {
    options = options_from(c);
  } catch (const UsageProblem& e) {
    std::cerr << "surfeltex evolve: " << e.what() << "\nRun with --help for more information.\n";
    return 2;
  }
  SigintGuard sigint;
  ProgressBar bar(std::filesystem::path(c.input).filename().string(), c.quiet);
  options.interrupter = &bar;

  sfl::Scene scene;
  try {
    scene = sfl::read_file(c.input);
  } catch (const sfl::Error& e) {
    throw std::runtime_error(e.what());
  }
  const Surfels surfels = surfels_of(scene, c.input);
  const std::uint64_t fingerprint = levelset::input_fingerprint(surfels.positions);

  levelset::EvolveResult result;
  bool resumed = false;
  if (!c.state.empty() && std::filesystem::exists(c.state)) {
    levelset::EvolvedState state = levelset::load_state(c.state);
    if (state.input_fingerprint != fingerprint || state.surfels.size() != surfels.positions.size())
      throw std::runtime_error(c.state + ": the state belongs to another input (surfels differ from " + c.input +
                               "); delete it to evolve again");
    // --curvature-speed auto continues a state of the node scheme's 3-voxel band on the node scheme
    if (c.curvature_speed == "auto" && state.level_set->half_width() < options.band_half_width)
      options.evolution.curvature_speed = levelset::CurvatureSpeed::Node;
    if (options.evolution.curvature_speed == levelset::CurvatureSpeed::Extension &&
        state.level_set->half_width() < options.band_half_width)
      throw std::runtime_error(
          c.state + ": the state's band is " + std::to_string(int(state.level_set->half_width())) +
          " voxels wide, --curvature-speed extension needs " +
          std::to_string(int(options.band_half_width)) + "; delete it to evolve again");
    result = levelset::continue_evolution(std::move(*state.level_set), std::move(state.surfels), state.steps,
                                          state.time, options);
    resumed = true;
  } else {
    result = levelset::evolve_surfels(surfels.positions, surfels.normals, surfels.radii, options);
  }
  // A run that ends without its criterion still writes the output (the last state) and
  // exits 0; the warning and STATS.json (stop_reached, stop_reason) say why.
  if (!result.stats.stop_reached) {
    const levelset::EvolveStats& st = result.stats;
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

  store_surfels(scene, result.positions, result.normals);
  try {
    sfl::write_file(c.output, scene);
  } catch (const sfl::Error& e) {
    throw std::runtime_error(e.what());
  }
  if (!c.state.empty()) levelset::save_state(c.state, levelset::state_from_result(result, fingerprint));
  if (!c.tracked_text.empty())
    write_text_file(c.tracked_text, [&](std::ostream& out) {
      levelset::write_tracked_text(out, result.surfels, result.curvatures);
    });
  if (!c.slice_csv.empty()) {
    const levelset::GridGeometry& g = result.level_set->geometry();
    if (c.slice_axis < 0 || c.slice_axis > 2) throw std::runtime_error(c.slice_csv + ": --slice-axis must be 0, 1 or 2");
    const int index = c.slice_index.value_or(g.dims[c.slice_axis] / 2);
    if (index < 0 || index >= g.dims[c.slice_axis])
      throw std::runtime_error(c.slice_csv + ": --slice-index " + std::to_string(index) + " is outside the grid");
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
  app.add_option("--speed", c->speed, "Normal speed a (normal motion default 1)");
  app.add_option("--b", c->b, "Curvature coefficient b >= 0 (curvature motion default 1)");
  app.add_option("--velocity", c->velocity, "Convection velocity VX VY VZ")->expected(3);
  auto* t = app.add_option("--time", c->time, "Stop at time T")->check(CLI::NonNegativeNumber);
  auto* s = app.add_option("--steps", c->steps, "Stop after N steps")->check(CLI::NonNegativeNumber);
  auto* u = app.add_option("--until", c->until, "Stop when the surface is: nonnegative-curvature | star-shaped")
                ->check(CLI::IsMember({"nonnegative-curvature", "star-shaped"}));
  t->excludes(s)->excludes(u);
  s->excludes(u);
  app.add_option("--accuracy", c->accuracy, "low | medium | high | veryhigh [high]")
      ->check(CLI::IsMember({"low", "medium", "high", "veryhigh", "very-high"}));
  auto* vs = app.add_option("--voxel-size", c->voxel_size, "Grid spacing h")->check(CLI::PositiveNumber);
  auto* res = app.add_option("--resolution", c->resolution, "Cells along the longest bounding-box axis")
                  ->check(CLI::PositiveNumber);
  vs->excludes(res);
  app.add_option("--cfl", c->cfl, "CFL number [0.5]")->check(CLI::Range(1e-3, 1.0));
  app.add_option("--reinit-every", c->reinit_every,
                 "Reinitialise every N steps (0: only once the front may have moved a voxel) [5]")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--band", c->band,
                 "Band half-width in voxels [3; 5 with the extension]. With 6 and a reinitialisation every 5 "
                 "steps (the default) the node scheme is second order, on twice the voxels (docs/numerics.md)")
      ->check(CLI::Range(levelset::kMinBandHalfWidth, levelset::kMaxBandHalfWidth));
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
