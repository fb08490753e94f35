#include "levelset/numerics/evolve_pipeline.h"
#include "levelset/base/error.h"

#include "levelset/base/parallel.h"

#include <glm/geometric.hpp>

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_set>
#include <utility>

namespace levelset::numerics {

const char* to_string(StopCriterion c) {
  switch (c) {
  case StopCriterion::Time: return "time";
  case StopCriterion::Steps: return "steps";
  case StopCriterion::NonnegativeCurvature: return "nonnegative-curvature";
  case StopCriterion::StarShaped: return "star-shaped";
  }
  return "unknown";
}

StopCriterion stop_criterion_from_string(std::string_view name) {
  for (StopCriterion c : {StopCriterion::Time, StopCriterion::Steps, StopCriterion::NonnegativeCurvature,
                          StopCriterion::StarShaped})
    if (name == to_string(c)) return c;
  throw usage_error("unknown stop criterion '" + std::string(name) +
                              "' (expected time, steps, nonnegative-curvature or star-shaped)");
}

EvolutionOptions EvolveOptions::default_evolution_options() {
  EvolutionOptions o;
  o.motion.curvature_coefficient = 1.0;
  o.accuracy = Accuracy::High;
  o.preserve_topology = true;
  // Off here: with topology preservation on, the thin-band reinitialisations can keep a
  // model with thin parts from ever becoming star-shaped (docs/numerics.md).
  o.reinit_when_thin = false;
  // Reinitialised on demand (the library's default): a block once its front may have moved a
  // voxel, with its neighbours. On the analytic sphere that is 3x more accurate than every 5
  // steps, and the reference models map with the same flipped triangles (docs/numerics.md).
  return o;
}

double peak_rss_mb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return double(usage.ru_maxrss) / 1024.0; // Linux: kilobytes
}

SurfaceCheck check_surface(const FieldSampler& field, const std::vector<TrackedSurfel>& surfels,
                           const std::optional<Vec3>& star_center, double curvature_threshold,
                           std::span<const std::uint32_t> order) {
  SurfaceCheck check;
  if (surfels.empty()) return check;
  Vec3 c{0.0};
  if (star_center) {
    c = *star_center;
  } else {
    for (const TrackedSurfel& s : surfels) c += s.position;
    c /= double(surfels.size());
  }
  const double h = field.geometry().spacing;
  std::vector<double> curvature(surfels.size()), residual(surfels.size());
  std::vector<char> star(surfels.size());
  if (!order.empty() && order.size() != surfels.size())
    throw usage_error("check_surface: the order must list every surfel");
  parallel_for(0, std::int64_t(surfels.size()), 256, [&](std::int64_t k) {
    const std::size_t i = order.empty() ? std::size_t(k) : std::size_t(order[std::size_t(k)]);
    const Vec3& x = surfels[i].position;
    const FieldSample f = field.sample(x);
    curvature[i] = f.curvature;
    residual[i] = std::abs(f.value) / h;
    star[i] = glm::dot(surfels[i].normal, x - c) > 0.0 ? 1 : 0;
  });
  const auto lowest = std::min_element(curvature.begin(), curvature.end());
  check.min_curvature = *lowest;
  check.min_index = std::size_t(lowest - curvature.begin());
  check.below_threshold = std::size_t(std::count_if(curvature.begin(), curvature.end(),
                                                    [&](double k) { return k < curvature_threshold; }));
  check.max_residual = *std::max_element(residual.begin(), residual.end());
  std::size_t count = 0;
  for (char s : star) count += std::size_t(s);
  check.star_fraction = double(count) / double(surfels.size());
  return check;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// CPU time of the process, all threads (a figure independent of other jobs on the machine).
double process_cpu_seconds() {
  timespec t{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t) != 0) return 0.0;
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void validate(const EvolveOptions& o) {
  if (o.check_every < 1) throw usage_error("evolve: check_every must be >= 1");
  if (o.max_steps < 0) throw usage_error("evolve: max_steps must be >= 0");
  if (o.stop == StopCriterion::Time && !(o.stop_time >= 0.0 && std::isfinite(o.stop_time)))
    throw usage_error("evolve: stop time must be a finite number >= 0");
  if (o.stop == StopCriterion::Steps && o.stop_steps < 0)
    throw usage_error("evolve: stop steps must be >= 0");
  if (!(o.curvature_tolerance >= 0.0)) throw usage_error("evolve: curvature tolerance must be >= 0");
  if (o.stall_steps < 0 || !(o.pin_distance >= 0.0))
    throw usage_error("evolve: stall_steps and pin_distance must be >= 0");
}

/// How far the surface may move outward during the run (GridBoundsOptions::reach) on a grid of
/// spacing h. Under speed a - b kappa (plus convection V) a sphere about the surface grows at
/// most at a + |V|, so the reach is that times the flow time; a step moves the front at most a
/// CFL fraction of a voxel (the hyperbolic time step), so a step count reaches that far. For
/// until-criteria the time is not known beforehand: nothing is added, and the evolution stops
/// with FrontAtBoundary if the front gets to the boundary. |V| is taken at the surfels at t = 0.
double motion_reach(const EvolveOptions& o, std::span<const Vec3> positions, double h) {
  const Motion& m = o.evolution.motion;
  double speed = std::max(m.normal_speed, 0.0);
  if (m.has_convection()) {
    double v = 0.0;
    for (const Vec3& p : positions) v = std::max(v, glm::length(m.velocity(p, 0.0)));
    speed += v;
  }
  if (!(speed > 0.0)) return 0.0;
  if (o.stop == StopCriterion::Time) return speed * o.stop_time;
  if (o.stop == StopCriterion::Steps) return double(o.stop_steps) * o.evolution.cfl * h;
  return 0.0;
}

bool criterion_holds(const EvolveOptions& o, const SurfaceCheck& check, double h) {
  if (o.stop == StopCriterion::NonnegativeCurvature) return check.min_curvature >= -o.curvature_tolerance / h;
  if (o.stop == StopCriterion::StarShaped) return check.star_fraction >= 1.0;
  return false;
}

/// The evolution loop shared by evolve_surfels() and continue_evolution().
void run(LevelSet& level_set, SurfelTracker& tracker, std::int64_t steps_done, double time_done,
         const EvolveOptions& options, EvolveResult& result) {
  EvolutionOptions evo_options = options.evolution;
  evo_options.interrupter = nullptr; // checked here, with a percentage
  Evolution evolution(level_set, evo_options);
  const double h = level_set.geometry().spacing;
  Interrupter* interrupter = options.interrupter;
  const auto t0 = Clock::now();
  const double cpu0 = process_cpu_seconds();
  if (interrupter != nullptr) interrupter->start("evolution");

  std::int64_t steps = 0;
  double time = time_done;
  double active_sum = 0.0;
  double last_dt = 0.0;
  const bool until = options.stop == StopCriterion::NonnegativeCurvature || options.stop == StopCriterion::StarShaped;
  const double threshold = -options.curvature_tolerance / h;
  // Stall watch (NonnegativeCurvature with topology preservation): the best state so far,
  // the step it was reached, and the nodes the topology constraint refused since then.
  const bool watch_pins = options.stop == StopCriterion::NonnegativeCurvature && options.stall_steps > 0 &&
                          options.evolution.preserve_topology;
  double best_min = -std::numeric_limits<double>::infinity();
  std::size_t best_below = std::numeric_limits<std::size_t>::max();
  std::int64_t best_step = 0;
  std::unordered_set<std::int64_t> refused_keys;
  std::vector<Vec3> refused_points;
  const GridGeometry& geometry = level_set.geometry();
  const auto collect_refused = [&]() {
    for (const Index3& n : evolution.refused_nodes()) {
      const std::int64_t key = (std::int64_t(n.z) * geometry.dims.y + n.y) * geometry.dims.x + n.x;
      if (refused_keys.insert(key).second) refused_points.push_back(geometry.node_to_world(n));
    }
  };
  const auto pinned = [&](const SurfaceCheck& check) {
    const Vec3& worst = tracker.surfels()[check.min_index].position;
    const double reach2 = options.pin_distance * h * options.pin_distance * h;
    return std::any_of(refused_points.begin(), refused_points.end(),
                       [&](const Vec3& p) { return glm::dot(p - worst, p - worst) <= reach2; });
  };
  std::string reason;
  const auto done_now = [&]() -> bool {
    switch (options.stop) {
    case StopCriterion::Steps: return steps_done + steps >= options.stop_steps;
    case StopCriterion::Time: return time >= options.stop_time - 1e-12 * std::max(1.0, options.stop_time);
    default: {
      const SurfaceCheck check =
          check_surface(evolution.sampler(), tracker.surfels(), options.star_center, threshold, tracker.spatial_order());
      if (criterion_holds(options, check, h)) return true;
      if (!watch_pins) return false;
      if (check.min_curvature > best_min + 1e-3 / h || check.below_threshold < best_below) {
        best_min = std::max(best_min, check.min_curvature);
        best_below = std::min(best_below, check.below_threshold);
        best_step = steps;
        refused_keys.clear();
        refused_points.clear();
        return false;
      }
      // A plateau counts once it is stall_steps long and as long as the run before it (a
      // transient hold, e.g. a hole kept open while the tube around it still thins, ends
      // within about the time it took to form; the test case of a torus: 13 steps after a
      // 100-step plateau).
      const std::int64_t plateau = steps - best_step;
      if (plateau >= options.stall_steps && plateau >= best_step && pinned(check)) {
        reason = "topology-pinned";
        return true;
      }
      return false;
    }
    }
  };
  bool done = done_now();
  while (!done) {
    if (until && steps >= options.max_steps) {
      reason = "max-steps";
      break;
    }
    double percent = -1.0;
    if (options.stop == StopCriterion::Steps && options.stop_steps > 0)
      percent = 100.0 * double(steps_done + steps) / double(options.stop_steps);
    else if (options.stop == StopCriterion::Time && options.stop_time > 0.0)
      percent = 100.0 * time / options.stop_time;
    check_interrupt(interrupter, percent);

    if (options.stop == StopCriterion::Time) {
      const double target = std::min(options.stop_time, evolution.time() + time_done + evolution.stable_dt());
      evolution.advance_to(target - time_done, &tracker);
    } else {
      evolution.step(&tracker);
    }
    ++steps;
    if (watch_pins) collect_refused();
    time = time_done + evolution.time();
    last_dt = evolution.last_dt();
    active_sum += double(evolution.active_voxel_count());
    if (!until || steps % options.check_every == 0) done = done_now();
  }
  if (interrupter != nullptr) interrupter->end();
  result.stats.seconds_evolve = seconds_since(t0);
  result.stats.cpu_seconds_evolve = process_cpu_seconds() - cpu0;

  const auto field = evolution.sampler(); // node fields of the final level, shared with the last check
  const SurfaceCheck check =
      check_surface(field, tracker.surfels(), options.star_center, threshold, tracker.spatial_order());
  EvolveStats& st = result.stats;
  st.steps = steps_done + evolution.steps();
  st.time = time;
  st.dt_last = last_dt;
  st.grid = level_set.geometry();
  st.active_voxels_mean = steps > 0 ? active_sum / double(steps) : double(level_set.active_voxel_count());
  st.ns_per_voxel_step = active_sum > 0.0 ? st.seconds_evolve * 1e9 / active_sum : 0.0;
  st.surfels_out = tracker.size();
  st.stop_reached = options.stop == StopCriterion::Time || options.stop == StopCriterion::Steps
                        ? true
                        : criterion_holds(options, check, h);
  st.stop_reason = st.stop_reached ? "criterion" : reason.empty() ? "max-steps" : reason;
  st.negative_surfels = options.stop == StopCriterion::NonnegativeCurvature ? check.below_threshold : 0;
  st.min_curvature = check.min_curvature;
  st.star_fraction = check.star_fraction;
  st.max_residual = check.max_residual;
  st.unconverged = tracker.unconverged_last();
  st.separated_pairs = tracker.separated_total();
  st.reseated_surfels = tracker.reseated_total();
  st.topology_rejections = evolution.stats().topology_rejections;
  st.reinitializations = evolution.stats().reinitializations;

  result.surfels = tracker.surfels();
  result.positions = tracker.positions();
  result.normals = tracker.normals();
  result.curvatures = tracker.curvatures(field);
  st.coincident_pairs = find_coincident(result.positions, 1e-6 * h).size();
  st.peak_rss_mb = peak_rss_mb();
}

} // namespace

EvolveResult evolve_surfels(std::span<const Vec3> positions, std::span<const Vec3> normals,
                            std::span<const double> radii, const EvolveOptions& options) {
  validate(options);
  if (positions.empty()) throw usage_error("evolve: no surfels");
  if (normals.size() != positions.size() || radii.size() != positions.size())
    throw usage_error("evolve: positions, normals and radii differ in size");
  if (options.evolution.threads > 0) set_thread_count(options.evolution.threads);
  EvolveResult result;
  result.stats.surfels_in = positions.size();

  const auto t0 = Clock::now();
  if (options.interrupter != nullptr) options.interrupter->start("signed distance");
  // The grid holds the motion's reach, with the band's width to spare beyond it.
  GridBoundsOptions grid_options = options.grid;
  grid_options.margin_voxels = std::max(grid_options.margin_voxels, int(std::ceil(options.band_half_width)) + 1);
  result.bounds = make_grid_bounds(positions, radii, grid_options);
  for (int pass = 0; pass < 2; ++pass) { // a coarser grid (budgets) takes longer steps: reach again
    const double reach = motion_reach(options, positions, result.bounds.geometry.spacing);
    if (!(reach > grid_options.reach)) break;
    grid_options.reach = reach;
    result.bounds = make_grid_bounds(positions, radii, grid_options);
  }
  const SurfelSdf sdf(positions, normals, radii, options.sdf);
  result.stats.repaired_normals = sdf.repaired_normals();
  result.stats.spacing_source = to_string(result.bounds.spacing_source);
  LevelSet level_set =
      LevelSet::from_source(result.bounds.geometry, options.band_half_width, sdf, options.interrupter);
  if (options.interrupter != nullptr) options.interrupter->end();

  SurfelTracker tracker(positions, sdf.normals(), options.tracker);
  tracker.project(level_set.sampler()); // onto the discrete zero set before the first step
  result.stats.seconds_sdf = seconds_since(t0);

  run(level_set, tracker, 0, 0.0, options, result);
  result.level_set.emplace(std::move(level_set));
  return result;
}

EvolveResult continue_evolution(LevelSet level_set, std::vector<TrackedSurfel> surfels, std::int64_t steps_done,
                                double time_done, const EvolveOptions& options) {
  validate(options);
  if (options.evolution.threads > 0) set_thread_count(options.evolution.threads);
  EvolveResult result;
  result.stats.surfels_in = surfels.size();
  result.stats.spacing_source = "state";
  std::vector<Vec3> positions(surfels.size());
  for (std::size_t i = 0; i < surfels.size(); ++i) positions[i] = surfels[i].original;
  SurfelTracker tracker(positions, {}, options.tracker);
  tracker.set_surfels(std::move(surfels));
  run(level_set, tracker, steps_done, time_done, options, result);
  result.bounds.geometry = level_set.geometry();
  result.level_set.emplace(std::move(level_set));
  return result;
}

} // namespace levelset::numerics
