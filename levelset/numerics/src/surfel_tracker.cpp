#include "levelset/numerics/surfel_tracker.h"
#include "levelset/base/error.h"

#include "close_pairs.h"

#include "levelset/base/parallel.h"
#include "levelset/surfels/neighbor_query.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace levelset::numerics {

namespace {

Index3 cell_of(const GridGeometry& g, const Vec3& p) {
  const Vec3 x = glm::floor(g.world_to_index(p));
  return Index3(x);
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

} // namespace

SurfelTracker::SurfelTracker(std::span<const Vec3> positions, std::span<const Vec3> normals,
                             const SurfelTrackerOptions& options)
    : options_(options) {
  if (!normals.empty() && normals.size() != positions.size())
    throw usage_error("surfel tracker: positions and normals differ in size");
  if (options.projection_iterations < 0) throw usage_error("surfel tracker: negative iterations");
  surfels_.resize(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (!finite(positions[i])) throw usage_error("surfel tracker: non-finite position");
    surfels_[i].original = positions[i];
    surfels_[i].position = positions[i];
    if (!normals.empty()) {
      const double len = glm::length(normals[i]);
      surfels_[i].normal = len > 0.0 ? normals[i] / len : Vec3(0.0);
    }
  }
}

template <typename Fn>
void SurfelTracker::for_each_surfel(std::int64_t n, Fn&& fn) const {
  const std::span<const std::uint32_t> order = spatial_order();
  if (order.empty())
    parallel_for(0, n, options_.grain, [&](std::int64_t i) { fn(std::size_t(i)); });
  else
    parallel_for(0, n, options_.grain, [&](std::int64_t k) { fn(std::size_t(order[std::size_t(k)])); });
}

std::span<const std::uint32_t> SurfelTracker::spatial_order() const {
  if (!close_ || close_->order().size() != surfels_.size()) return {};
  return close_->order();
}

SurfelTracker::~SurfelTracker() = default;
SurfelTracker::SurfelTracker(SurfelTracker&&) noexcept = default;
SurfelTracker& SurfelTracker::operator=(SurfelTracker&&) noexcept = default;

void SurfelTracker::set_surfels(std::vector<TrackedSurfel> surfels) {
  if (surfels.size() != surfels_.size())
    throw usage_error("surfel tracker: set_surfels with a different surfel count");
  surfels_ = std::move(surfels);
}

void SurfelTracker::on_stage(const FieldSampler& field, double dt, int stage, int stages) {
  if (stages < 1 || stages > 3 || stage < 0 || stage >= stages)
    throw usage_error("surfel tracker: unsupported Runge-Kutta stage " +
                                std::to_string(stage) + " of " + std::to_string(stages));
  if (stage == 0) step_start_.resize(surfels_.size());
  const auto n = std::int64_t(surfels_.size());
  for_each_surfel(n, [&](std::size_t i) {
    Vec3& x = surfels_[i].position; // the stage's input
    if (stage == 0) step_start_[i] = x;
    const Vec3 v = field.velocity(x);
    const Vec3 euler = x + dt * (finite(v) ? v : Vec3(0.0));
    const Vec3& x0 = step_start_[i];
    // Convex combinations of the TVD-RK schemes (Shu–Osher form).
    if (stage == 0) {
      x = euler;
    } else if (stages == 2) { // Heun: x = (x0 + (x1 + dt v(x1))) / 2
      x = 0.5 * (x0 + euler);
    } else if (stage == 1) { // RK3: x2 = 3/4 x0 + 1/4 (x1 + dt v(x1))
      x = 0.75 * x0 + 0.25 * euler;
    } else { // RK3: x = 1/3 x0 + 2/3 (x2 + dt v(x2))
      x = (1.0 / 3.0) * x0 + (2.0 / 3.0) * euler;
    }
  });
}

void SurfelTracker::on_step_end(const FieldSampler& field, double /*time*/, int /*step*/) {
  project(field);
  separate(field);
  ++steps_;
}

std::size_t SurfelTracker::project(const FieldSampler& field) {
  unconverged_last_ = project_subset(field, nullptr);
  if (unconverged_last_ > 0 && options_.reseat_distance > 0.0 && options_.projection_iterations > 0) reseat_lost(field);
  return unconverged_last_;
}

void SurfelTracker::reseat_lost(const FieldSampler& field) {
  const double h = field.geometry().spacing, limit = options_.reseat_distance * h;
  const double tol = options_.projection_tolerance * h;
  std::vector<double> residual(surfels_.size());
  for_each_surfel(std::int64_t(surfels_.size()),
                  [&](std::size_t i) { residual[i] = std::abs(field.value(surfels_[i].position)); });
  // Anchors: the surfels the projection put on the surface (those merely near it if none).
  std::vector<std::size_t> lost, anchor_index;
  for (std::size_t i = 0; i < surfels_.size(); ++i) {
    if (residual[i] > limit) lost.push_back(i);
    if (residual[i] < tol) anchor_index.push_back(i);
  }
  if (lost.empty()) return;
  if (anchor_index.empty())
    for (std::size_t i = 0; i < surfels_.size(); ++i)
      if (residual[i] <= limit) anchor_index.push_back(i);
  if (anchor_index.empty()) return;
  std::vector<Vec3> anchors;
  for (const std::size_t i : anchor_index) anchors.push_back(surfels_[i].position);
  const surfels::NeighborQuery query(anchors);
  std::vector<std::size_t> anchor_of(lost.size());
  for (std::size_t l = 0; l < lost.size(); ++l) {
    // Beside the nearest surfel on the surface, offset within its tangent plane the way the
    // lost one lies from it (at most half a voxel): surfels lost together keep their
    // arrangement instead of landing on one point for the separation to pull apart.
    TrackedSurfel& s = surfels_[lost[l]];
    const std::size_t k = query.nearest(s.position);
    anchor_of[l] = anchor_index[k];
    const Vec3& n = surfels_[anchor_index[k]].normal;
    Vec3 offset = s.position - anchors[k];
    offset -= glm::dot(offset, n) * n;
    const double len = glm::length(offset);
    if (len > 0.5 * h) offset *= 0.5 * h / len;
    s.position = anchors[k] + offset;
  }
  project_subset(field, &lost);
  // Where phi is flat (a collapsed part held by the topology constraint) Newton can jump off
  // again: such a surfel takes its anchor's place instead, a pair the separation pulls apart.
  std::size_t still = 0;
  for (std::size_t l = 0; l < lost.size(); ++l) {
    TrackedSurfel& s = surfels_[lost[l]];
    double r = std::abs(field.value(s.position));
    if (r > residual[anchor_of[l]]) {
      const TrackedSurfel& anchor = surfels_[anchor_of[l]];
      s.position = anchor.position, s.cell = anchor.cell, s.normal = anchor.normal;
      r = residual[anchor_of[l]];
    }
    still += r < tol ? 0 : 1;
  }
  // The reseated surfels count like the others again.
  unconverged_last_ = unconverged_last_ - lost.size() + still;
  reseated_total_ += lost.size();
}

std::size_t SurfelTracker::separate(const FieldSampler& field) {
  if (!(options_.min_separation > 0.0) || surfels_.size() < 2) return 0;
  const GridGeometry& geometry = field.geometry();
  const double s = options_.min_separation * geometry.spacing;
  std::size_t separated = 0;
  points_.resize(surfels_.size());
  parallel_for(0, std::int64_t(surfels_.size()), options_.grain,
               [&](std::int64_t i) { points_[std::size_t(i)] = surfels_[std::size_t(i)].position; });
  if (!close_) close_ = std::make_unique<detail::CellSortedPoints>();
  close_->update(points_, geometry);
  std::vector<CoincidentPair> pairs;
  std::vector<char> moved_flag;
  std::vector<std::size_t> moved;
  // A few Jacobi sweeps: each close pair moves apart by the missing distance, half each,
  // in the tangent plane of the pair's mean normal; then the moved surfels are re-projected.
  // After the first sweep only pairs with a moved surfel can be close.
  for (int sweep = 0; sweep < 4; ++sweep) {
    close_->pairs_closer_than(points_, s, pairs, sweep == 0 ? nullptr : &moved_flag);
    if (pairs.empty()) break;
    separated += pairs.size();
    std::vector<Vec3> shift(points_.size(), Vec3(0.0));
    moved.clear();
    for (const CoincidentPair& pair : pairs) {
      const std::size_t i = pair.first, j = pair.second;
      Vec3 n = surfels_[i].normal + surfels_[j].normal;
      const double n_len = glm::length(n);
      n = n_len > 0.0 ? n / n_len : Vec3(0.0, 0.0, 1.0);
      Vec3 d = points_[j] - points_[i];
      d -= glm::dot(d, n) * n;
      double len = glm::length(d);
      if (!(len > 0.0)) { // exactly on top of each other: a fixed tangent direction
        const Vec3 axis = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
        d = glm::cross(n, axis);
        len = glm::length(d);
      }
      const Vec3 push = (0.5 * (s - pair.distance) / len + 1e-3 * s / len) * d;
      shift[i] -= push;
      shift[j] += push;
      moved.push_back(i);
      moved.push_back(j);
    }
    std::sort(moved.begin(), moved.end());
    moved.erase(std::unique(moved.begin(), moved.end()), moved.end());
    for (std::size_t i : moved) surfels_[i].position += shift[i];
    project_subset(field, &moved);
    moved_flag.assign(surfels_.size(), 0);
    for (std::size_t i : moved) {
      points_[i] = surfels_[i].position;
      moved_flag[i] = 1;
    }
    close_->update(points_, geometry, &moved);
  }
  separated_total_ += separated;
  return separated;
}

std::size_t SurfelTracker::project_subset(const FieldSampler& field, const std::vector<std::size_t>* subset) {
  const GridGeometry& g = field.geometry();
  const double h = g.spacing;
  const double tol = options_.projection_tolerance * h;
  const double max_move = options_.max_projection_move * h;
  std::atomic<std::size_t> unconverged{0};
  const auto n = std::int64_t(subset != nullptr ? subset->size() : surfels_.size());
  const auto project_one = [&](std::size_t i) {
    TrackedSurfel& s = surfels_[i];
    Vec3 x = s.position;
    // value and gradient from one pass over the 8 corners, per Newton step
    FieldSample at = field.sample(x, false);
    double phi = at.value;
    for (int it = 0; it < options_.projection_iterations && std::abs(phi) >= tol; ++it) {
      const double g2 = glm::dot(at.gradient, at.gradient);
      if (!(g2 > 1e-12) || !std::isfinite(g2)) break;
      Vec3 step = (phi / g2) * at.gradient;
      const double len = glm::length(step);
      if (len > max_move) step *= max_move / len;
      const Vec3 candidate = x - step;
      const FieldSample next = field.sample(candidate, false);
      if (!std::isfinite(next.value)) break;
      x = candidate;
      at = next;
      phi = next.value;
    }
    if (!(std::abs(phi) < tol)) unconverged.fetch_add(1, std::memory_order_relaxed);
    s.position = x;
    s.cell = cell_of(g, x);
    const double len = glm::length(at.gradient);
    if (len > 1e-12 && std::isfinite(len)) s.normal = at.gradient / len;
  };
  if (subset != nullptr)
    parallel_for(0, n, options_.grain, [&](std::int64_t k) { project_one((*subset)[std::size_t(k)]); });
  else
    for_each_surfel(n, project_one);
  return unconverged.load();
}

std::vector<Vec3> SurfelTracker::positions() const {
  std::vector<Vec3> out(surfels_.size());
  for (std::size_t i = 0; i < surfels_.size(); ++i) out[i] = surfels_[i].position;
  return out;
}

std::vector<Vec3> SurfelTracker::normals() const {
  std::vector<Vec3> out(surfels_.size());
  for (std::size_t i = 0; i < surfels_.size(); ++i) out[i] = surfels_[i].normal;
  return out;
}

std::vector<double> SurfelTracker::curvatures(const FieldSampler& field) const {
  std::vector<double> out(surfels_.size());
  for_each_surfel(std::int64_t(surfels_.size()),
                  [&](std::size_t i) { out[i] = field.curvature(surfels_[i].position); });
  return out;
}

std::vector<double> SurfelTracker::residuals(const FieldSampler& field) const {
  std::vector<double> out(surfels_.size());
  for_each_surfel(std::int64_t(surfels_.size()), [&](std::size_t i) { out[i] = field.value(surfels_[i].position); });
  return out;
}

std::vector<CoincidentPair> find_coincident(std::span<const Vec3> points, double tolerance) {
  std::vector<CoincidentPair> pairs;
  if (points.size() < 2) return pairs;
  const surfels::NeighborQuery query(points);
  // Exactly equal points have distance 0, so the radius must be > 0 even for tolerance 0.
  const double radius = std::max(tolerance, 1e-150);
  std::vector<surfels::Neighbor> found;
  for (std::size_t i = 0; i < points.size(); ++i) {
    query.radius(points[i], radius, found);
    for (const surfels::Neighbor& nb : found)
      if (nb.index > i) pairs.push_back({i, nb.index, std::sqrt(nb.distance_squared)});
  }
  std::sort(pairs.begin(), pairs.end(), [](const CoincidentPair& a, const CoincidentPair& b) {
    return a.first != b.first ? a.first < b.first : a.second < b.second;
  });
  return pairs;
}

} // namespace levelset::numerics
