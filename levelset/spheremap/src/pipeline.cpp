// Whole-model parameterization: first evolution (if needed), the projection to the sphere, and
// the choice among the chosen projection and its fallbacks.
#include "levelset/spheremap/pipeline.h"

#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/spheremap/quality.h"
#include "levelset/surfels/sfl_bridge.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace levelset::spheremap {

std::span<const EnumName<FirstEvolution>> first_evolution_names() {
  static constexpr EnumName<FirstEvolution> kNames[] = {
      {FirstEvolution::Auto, "auto",
       "none if the model is star-shaped or the projection needs none (harmonic, tutte, hierarchical), else star"},
      {FirstEvolution::None, "none", "the surfels as they are"},
      {FirstEvolution::Curvature, "curvature", "mean curvature flow until the mean curvature is >= 0 everywhere"},
      {FirstEvolution::StarShaped, "star", "mean curvature flow until the surface is star-shaped about its centroid"},
  };
  return kNames;
}

std::string_view to_string(FirstEvolution f) { return enum_name(first_evolution_names(), f); }
FirstEvolution first_evolution_from_string(std::string_view s) {
  return enum_from_name(first_evolution_names(), s, "first evolution");
}
std::string_view description(FirstEvolution f) { return enum_description(first_evolution_names(), f); }

int first_evolution_resolution(std::size_t surfels) {
  const double scaled = 64.0 * std::sqrt(double(surfels) / 32768.0);
  return int(std::clamp(std::round(scaled), 64.0, 128.0));
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The projections that map any closed genus-0 surface, with no first evolution.
bool maps_any_genus0(SphereProjection p) {
  return p == SphereProjection::Harmonic || p == SphereProjection::Tutte || p == SphereProjection::Hierarchical;
}

/// The projections that embed the surfel graph (and so take the input surface's fans).
bool maps_the_graph(SphereProjection p) { return p == SphereProjection::Tutte || p == SphereProjection::Hierarchical; }

/// What a pipeline run shares between its stages: the input surface, its fans and its planar
/// surfel graph, each built at most once (the fans for the surface check, the fold counts of
/// the star-shaped flow, the repair, the graph embeddings and the judge; the graph for the
/// surface check and the graph embeddings).
class Surface {
public:
  Surface(const surfels::SurfelCloud& model, const PipelineOptions& options, Interrupter* interrupter)
      : model_(model), options_(options), interrupter_(interrupter) {
    std::vector<double> radii = model.radii;
    if (radii.size() != model.size()) radii = surfels::estimate_radii(model.positions);
    input_ = TrackedSurface{model.positions, model.normals, std::move(radii)};
  }
  [[nodiscard]] const TrackedSurface& input() const { return input_; }
  [[nodiscard]] const surfels::SurfelCloud& model() const { return model_; }
  [[nodiscard]] const surfelgraph::SurfaceFans& fans() {
    if (!fans_) {
      const auto t0 = Clock::now();
      fans_ = surfelgraph::build_surface_fans(model_.positions, model_.normals, options_.fans, interrupter_);
      seconds_fans_ = seconds_since(t0);
    }
    return *fans_;
  }
  [[nodiscard]] double seconds_fans() const { return seconds_fans_; }

  /// Checks the surface, keeping the planar surfel graph the check builds.
  [[nodiscard]] surfelgraph::SurfaceCheck check(const surfelgraph::SurfaceCheckOptions& options) {
    return surfelgraph::check_surface(fans(), model_.positions, model_.normals, options, interrupter_, &graph_);
  }
  /// The planar surfel graph of the fans: the surface check's, else built on first use.
  [[nodiscard]] const surfelgraph::PlanarSurfelGraph& graph() {
    if (!graph_) {
      graph_.emplace();
      graph_->graph = surfelgraph::planar_surfel_graph(fans(), model_.positions, model_.normals, interrupter_,
                                                       graph_->stats);
    }
    return *graph_;
  }

  /// The candidate's map on its directions as stored.
  [[nodiscard]] Judgement judge(const Parameterization& param) {
    const std::vector<Vec3> stored = surfels::round_to_stored(param.directions);
    return {coincident_directions(stored, model_.positions), count_folds(fans(), stored)};
  }

private:
  const surfels::SurfelCloud& model_;
  const PipelineOptions& options_;
  Interrupter* interrupter_;
  TrackedSurface input_;
  std::optional<surfelgraph::SurfaceFans> fans_;
  std::optional<surfelgraph::PlanarSurfelGraph> graph_;
  double seconds_fans_ = 0.0;
};

FirstEvolution resolve_first_evolution(const PipelineOptions& options, double star_fraction) {
  if (options.first != FirstEvolution::Auto) return options.first;
  return star_fraction >= 1.0 || maps_any_genus0(options.sphere.projection) ? FirstEvolution::None
                                                                             : FirstEvolution::StarShaped;
}

/// The first evolution: curvature flow with surfel tracking until the mode's criterion. The
/// star-shaped mode runs in chunks of `check_every` steps up to `max_steps`, wherever the
/// surface then is (thin parts held by the topology constraint may never get star-shaped;
/// the repair takes care of what is left), and keeps the state whose projection folds least:
/// on such parts the tracked surfels crowd and cross as the flow goes on, so later is not
/// better. A star-shaped state always wins, as radial projection is one-to-one there.
TrackedSurface first_evolution(FirstEvolution mode, Surface& surface, const PipelineOptions& options,
                               Interrupter* interrupter, FirstEvolutionStats& stats) {
  const surfels::SurfelCloud& model = surface.model();
  numerics::EvolveOptions eo;
  eo.stop = mode == FirstEvolution::Curvature ? numerics::StopCriterion::NonnegativeCurvature : numerics::StopCriterion::StarShaped;
  if (options.sphere.center) eo.star_center = options.sphere.center;
  eo.grid.voxel_size = options.voxel_size;
  if (options.resolution > 0)
    eo.grid.resolution = options.resolution;
  else if (options.resolution == 0 && !(options.voxel_size > 0.0))
    eo.grid.resolution = first_evolution_resolution(model.size());
  eo.max_steps = options.max_steps;
  eo.interrupter = interrupter;
  const std::vector<double>& radii = surface.input().radii;
  numerics::EvolveResult r;
  if (mode == FirstEvolution::StarShaped) {
    const std::int64_t chunk = std::max<std::int64_t>(options.check_every, 1);
    auto count_state_folds = [&](const numerics::EvolveResult& state) {
      return count_folds(surface.fans(),
                         parameterize(TrackedSurface{state.positions, state.normals}, options.sphere).directions);
    };
    eo.stop = numerics::StopCriterion::Steps;
    eo.stop_steps = std::min(chunk, options.max_steps);
    r = numerics::evolve_surfels(model.positions, model.normals, radii, eo);
    double seconds_evolve = r.stats.seconds_evolve;
    std::vector<Vec3> best_positions = r.positions, best_normals = r.normals;
    std::size_t best_folds = count_state_folds(r);
    std::int64_t best_steps = r.stats.steps, checks_without_gain = 0;
    double best_time = r.stats.time, best_star = r.stats.star_fraction;
    while (r.stats.star_fraction < 1.0 && r.stats.steps < options.max_steps &&
           (options.fold_patience <= 0 || checks_without_gain < options.fold_patience)) {
      eo.stop_steps = std::min(r.stats.steps + chunk, options.max_steps);
      const double seconds_sdf = r.stats.seconds_sdf;
      numerics::EvolveResult next =
          numerics::continue_evolution(std::move(*r.level_set), std::move(r.surfels), r.stats.steps, r.stats.time, eo);
      seconds_evolve += next.stats.seconds_evolve;
      next.stats.seconds_sdf = seconds_sdf;
      r = std::move(next);
      const std::size_t folds = count_state_folds(r);
      if (folds < best_folds || r.stats.star_fraction >= 1.0) {
        best_folds = folds;
        best_positions = r.positions;
        best_normals = r.normals;
        best_steps = r.stats.steps;
        best_time = r.stats.time;
        best_star = r.stats.star_fraction;
        checks_without_gain = 0;
      } else {
        ++checks_without_gain;
      }
    }
    stats.steps_run = r.stats.steps;
    stats.folded_kept = best_folds;
    r.positions = std::move(best_positions);
    r.normals = std::move(best_normals);
    r.stats.steps = best_steps;
    r.stats.time = best_time;
    r.stats.seconds_evolve = seconds_evolve;
    r.stats.stop_reached = best_star >= 1.0;
  } else {
    r = numerics::evolve_surfels(model.positions, model.normals, radii, eo);
    stats.steps_run = r.stats.steps;
  }
  stats.ran = true;
  stats.steps = r.stats.steps;
  stats.time = r.stats.time;
  stats.grid = r.stats.grid;
  stats.seconds_sdf = r.stats.seconds_sdf;
  stats.seconds_evolve = r.stats.seconds_evolve;
  stats.stop_reached = r.stats.stop_reached;
  stats.min_curvature = r.stats.min_curvature;
  return TrackedSurface{std::move(r.positions), std::move(r.normals), radii};
}

/// One candidate of the choice: a projection and the surface it maps.
struct Candidate {
  SphereProjection projection;
  bool fallback; ///< maps the input surface; else the first evolution's
};

/// The candidates in order: the chosen projection, then each fallback that differs from it.
std::vector<Candidate> candidates(const PipelineOptions& options) {
  std::vector<Candidate> list{{options.sphere.projection, false}};
  for (const SphereProjection p : options.fallbacks)
    if (p != options.sphere.projection) list.push_back({p, true});
  return list;
}

/// A candidate's map, repaired, with its judgement.
struct Attempt {
  Parameterization param;
  RepairStats repair;
  Judgement judgement;
};

} // namespace

void validate_inputs(const surfels::SurfelCloud& model, const PipelineOptions& options) {
  if (model.size() == 0) throw bad_input("the model has no surfels");
  if (model.normals.size() != model.size() || (!model.radii.empty() && model.radii.size() != model.size()))
    throw bad_input("the model has " + std::to_string(model.size()) + " positions, " +
                    std::to_string(model.normals.size()) + " normals and " + std::to_string(model.radii.size()) +
                    " radii");
  auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  Vec3 lower(std::numeric_limits<double>::infinity()), upper(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (!finite(model.positions[i])) throw bad_input("position is not finite", {.surfel = i});
    if (!finite(model.normals[i])) throw bad_input("normal is not finite", {.surfel = i});
    if (!(glm::length(model.normals[i]) > 1e-12)) throw bad_input("normal is zero", {.surfel = i});
    if (!model.radii.empty() && !std::isfinite(model.radii[i])) throw bad_input("radius is not finite", {.surfel = i});
    lower = glm::min(lower, model.positions[i]);
    upper = glm::max(upper, model.positions[i]);
  }
  if (const std::optional<Vec3>& c = options.sphere.center) {
    if (!finite(*c)) throw usage_error("sphere centre is not finite");
    if (glm::any(glm::lessThan(*c, lower)) || glm::any(glm::greaterThan(*c, upper)))
      throw usage_error("sphere centre lies outside the model's bounding box");
  }
  if ((options.sphere.pole && !finite(*options.sphere.pole)) || (options.sphere.zero && !finite(*options.sphere.zero)))
    throw usage_error("pole axis or phi = 0 direction is not finite");
  if (options.max_steps < 1) throw usage_error("max steps must be at least 1");
  if (options.resolution < -1) throw usage_error("resolution must be -1, 0 or a grid size");
  if (!(options.voxel_size >= 0.0) || !std::isfinite(options.voxel_size))
    throw usage_error("voxel size must be finite and >= 0");
}

void check_orientation(const surfels::SurfelCloud& model) {
  Vec3 lower(std::numeric_limits<double>::infinity()), upper(-std::numeric_limits<double>::infinity());
  for (const Vec3& p : model.positions) lower = glm::min(lower, p), upper = glm::max(upper, p);
  // Outward normals enclose a positive volume: sum n . (x - c) dA = 3 V (divergence theorem),
  // with the splat areas r^2 as weights (1 where the radii are not known yet). Inward ones
  // (all flipped) would send the flow the wrong way for a minute before anything failed.
  const Vec3 middle = 0.5 * (lower + upper);
  double flux = 0.0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const double area = model.radii.empty() ? 1.0 : model.radii[i] * model.radii[i];
    flux += area * glm::dot(glm::normalize(model.normals[i]), model.positions[i] - middle);
  }
  if (model.size() >= 4 && !(flux > 0.0))
    throw bad_input("the normals point inward (the surface they orient encloses no positive volume); flip them");
}

namespace {

/// `given` with an automatic pole fixed to the input model's axis, never an evolved state's: the
/// same for every method and for every later run from the stored directions
/// (parameterization_from_directions() with the model's positions and radii).
/// @throw Error (Usage) if a phi = 0 direction given is parallel to it
PipelineOptions with_input_frame(const surfels::SurfelCloud& model, const PipelineOptions& given) {
  PipelineOptions options = given;
  if (!given.sphere.pole_automatic()) return options;
  const Vec3 pole = automatic_pole(model.positions, model.radii);
  if (given.sphere.zero && glm::length(glm::cross(pole, glm::normalize(*given.sphere.zero))) < 1e-9)
    throw usage_error("the automatic pole axis is parallel to the phi = 0 direction given; give the pole axis too");
  options.sphere.pole = pole;
  return options;
}

} // namespace

ModelParameterization parameterize_model(const surfels::SurfelCloud& model, const PipelineOptions& given,
                                         Interrupter* interrupter) {
  validate_inputs(model, given);
  const PipelineOptions options = with_input_frame(model, given);
  if (options.threads > 0) set_thread_count(options.threads);
  ModelParameterization out;
  Surface surface(model, options, interrupter);
  {
    const auto t0 = Clock::now();
    const StageScope stage(interrupter, "surface check");
    out.surface = surface.check(options.surface_check);
    out.seconds_check = seconds_since(t0);
  }
  if (!out.surface.closed_genus0() && !options.allow_open)
    throw bad_input("not one closed genus-0 surface: " + out.surface.summary() +
                    "; allow open surfaces (--allow-open) to map it anyway");
  if (out.surface.closed_genus0()) check_orientation(model);
  const Vec3 c0 = options.sphere.center.value_or(centroid(model.positions));
  out.evolution.star_fraction_before = star_shaped_fraction(surface.input(), c0);
  const FirstEvolution mode = resolve_first_evolution(options, out.evolution.star_fraction_before);
  out.evolution.mode = mode;
  out.tracked = mode == FirstEvolution::None ? surface.input()
                                             : first_evolution(mode, surface, options, interrupter, out.evolution);
  const Vec3 c1 = options.sphere.center.value_or(centroid(out.tracked.positions));
  out.evolution.star_fraction_after = star_shaped_fraction(out.tracked, c1);

  ProjectionStats projection_stats;
  auto attempt = [&](const Candidate& c) {
    // The fans are the input surface's: they serve the graph embeddings when the surface
    // mapped is the input itself.
    const TrackedSurface& mapped = c.fallback ? surface.input() : out.tracked;
    const bool on_input = c.fallback || mode == FirstEvolution::None;
    ParameterizationOptions sphere = options.sphere;
    sphere.projection = c.projection;
    const auto t0 = Clock::now();
    Attempt a;
    const bool graph = on_input && maps_the_graph(c.projection);
    a.param = parameterize(mapped, sphere, interrupter, &projection_stats, graph ? &surface.fans() : nullptr,
                           graph ? &surface.graph() : nullptr);
    if (c.projection == SphereProjection::Harmonic) out.harmonic = projection_stats.harmonic;
    if (c.projection == SphereProjection::Tutte) out.tutte = projection_stats.tutte;
    if (c.projection == SphereProjection::Hierarchical) out.hierarchical = projection_stats.hierarchical;
    out.seconds_projection += seconds_since(t0);
    if (options.repair_folds) {
      if (interrupter != nullptr) interrupter->start("repair");
      a.repair = repair_foldovers(surface.fans(), a.param.directions, options.repair, interrupter);
      if (interrupter != nullptr) interrupter->end();
    }
    a.judgement = surface.judge(a.param);
    return a;
  };

  // The choice: every candidate in turn until one is one-to-one, the best judged kept.
  std::optional<Attempt> best;
  double seconds_repair = 0.0;
  for (const Candidate& c : candidates(options)) {
    if (best && best->judgement.one_to_one()) break;
    Attempt a;
    try {
      a = attempt(c);
    } catch (const Error& e) { // the model defeats a fallback (not the user's settings, not a cancel)
      if (!c.fallback || e.kind() == ErrorKind::Cancelled || e.kind() == ErrorKind::Usage) throw;
      if (interrupter != nullptr) interrupter->end();
      out.fallbacks.push_back({c.projection, 0, 0, false, e.what()});
      continue;
    }
    seconds_repair += a.repair.seconds;
    const bool kept = !best || a.judgement.better_than(best->judgement);
    if (c.fallback) {
      if (kept)
        for (FallbackOutcome& earlier : out.fallbacks) earlier.kept = false;
      out.fallbacks.push_back({c.projection, a.judgement.folded, a.judgement.coincident, kept, {}});
    }
    if (kept) best = std::move(a);
  }
  out.param = std::move(best->param);
  out.param.directions = surfels::round_to_stored(out.param.directions);
  out.repair = best->repair;
  out.repair.seconds = seconds_repair + surface.seconds_fans(); // the fans are part of the repair's cost
  return out;
}

} // namespace levelset::spheremap
