#include "levelset/numerics/surfel_sdf.h"
#include "levelset/base/error.h"

#include "levelset/base/parallel.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace levelset::numerics {

namespace {

std::vector<Vec3> checked_positions(std::span<const Vec3> positions) {
  if (positions.empty()) throw usage_error("surfel SDF: no surfels");
  for (const Vec3& p : positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw usage_error("surfel SDF: non-finite position");
  return {positions.begin(), positions.end()};
}

} // namespace

SurfelSdf::SurfelSdf(std::span<const Vec3> positions, std::span<const Vec3> normals,
                     std::span<const double> radii, const SurfelSdfOptions& options)
    : positions_(checked_positions(positions)), options_(options), query_(positions_) {
  if (normals.size() != positions.size() || radii.size() != positions.size())
    throw usage_error("surfel SDF: positions, normals and radii differ in size");
  if (options.neighbors < 1 || options.neighbors > 64)
    throw usage_error("surfel SDF: neighbors must be in [1, 64]");
  if (!(options.disc_scale >= 0.0)) throw usage_error("surfel SDF: disc_scale must be >= 0");
  normals_.reserve(normals.size());
  for (const Vec3& n : normals) {
    const double len = glm::length(n);
    if (!(len > 1e-12) || !std::isfinite(len)) throw usage_error("surfel SDF: zero or non-finite normal");
    normals_.push_back(n / len);
  }
  radii_.reserve(radii.size());
  for (double r : radii) {
    if (!(r > 0.0) || !std::isfinite(r)) throw usage_error("surfel SDF: radius must be positive");
    radii_.push_back(r);
  }
  if (options.repair_orientation) repair_orientation();
  estimate_curvature();
}

void SurfelSdf::estimate_curvature() {
  // Mean normal curvature from the heights of same-sheet neighbours over the tangent
  // plane: a surface of normal curvature kappa drops by kappa t^2 / 2 at tangential offset t.
  curvature_.assign(positions_.size(), 0.0);
  const std::size_t k = std::size_t(options_.neighbors) + 1;
  parallel_for(0, std::int64_t(positions_.size()), 512, [&](std::int64_t ii) {
    const auto i = std::size_t(ii);
    surfels::Neighbor buffer[65];
    const std::size_t count = query_.knn(positions_[i], std::span<surfels::Neighbor>(buffer, k));
    double sum = 0.0, weights = 0.0;
    for (std::size_t m = 0; m < count; ++m) {
      const std::size_t j = buffer[m].index;
      if (j == i || buffer[m].distance_squared <= 0.0) continue;
      const Vec3 d = positions_[j] - positions_[i];
      const double height = glm::dot(normals_[i], d);
      const double t2 = buffer[m].distance_squared - height * height;
      if (4.0 * height * height >= buffer[m].distance_squared || t2 <= 0.0) continue;
      const double w = 1.0 / std::sqrt(buffer[m].distance_squared);
      sum += w * (-2.0 * height / t2);
      weights += w;
    }
    const double limit = 1.0 / radii_[i];
    curvature_[i] = weights > 0.0 ? std::clamp(sum / weights, -limit, limit) : 0.0;
  });
}

void SurfelSdf::repair_orientation() {
  // A normal is flipped when it disagrees with the neighbours on its own sheet: those
  // near its tangent plane (|n_i . (x_j - x_i)| < |x_j - x_i| / 2), which excludes the
  // far side of a thin part. Each pass decides on the previous pass's normals, then applies
  // all flips at once (order-independent); a few passes settle clusters of bad normals.
  const std::size_t k = std::size_t(options_.neighbors) + 1;
  const std::vector<Vec3> input = normals_;
  std::vector<char> flip(positions_.size(), 0);
  for (int pass = 0; pass < 3; ++pass) {
    std::atomic<std::int64_t> changed{0};
    parallel_for(0, std::int64_t(positions_.size()), 512, [&](std::int64_t ii) {
      const auto i = std::size_t(ii);
      surfels::Neighbor buffer[65];
      const std::size_t count = query_.knn(positions_[i], std::span<surfels::Neighbor>(buffer, k));
      double agreement = 0.0;
      for (std::size_t m = 0; m < count; ++m) {
        const std::size_t j = buffer[m].index;
        if (j == i || buffer[m].distance_squared <= 0.0) continue;
        const Vec3 d = positions_[j] - positions_[i];
        const double off_plane = glm::dot(normals_[i], d);
        if (4.0 * off_plane * off_plane >= buffer[m].distance_squared) continue;
        agreement += glm::dot(normals_[i], normals_[j]) / std::sqrt(buffer[m].distance_squared);
      }
      flip[i] = agreement < 0.0 ? 1 : 0;
      if (flip[i] != 0) changed.fetch_add(1, std::memory_order_relaxed);
    });
    if (changed.load() == 0) break;
    for (std::size_t i = 0; i < positions_.size(); ++i)
      if (flip[i] != 0) normals_[i] = -normals_[i];
  }
  repaired_ = 0;
  for (std::size_t i = 0; i < positions_.size(); ++i)
    if (glm::dot(normals_[i], input[i]) < 0.0) ++repaired_;
}

double SurfelSdf::evaluate(const Vec3& p, bool with_sign) const {
  constexpr std::size_t kMaxNeighbors = 64;
  surfels::Neighbor buffer[kMaxNeighbors];
  const std::size_t count = query_.knn(p, std::span<surfels::Neighbor>(buffer, std::size_t(options_.neighbors)));
  double best = std::numeric_limits<double>::infinity();
  double vote = 0.0;      // all neighbours: cosine to p, weighted by 1 / distance^2
  double over_vote = 0.0; // neighbours whose splat p lies over: curvature-corrected height
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = buffer[k].index;
    const Vec3& n = normals_[i];
    const Vec3 offset = p - positions_[i];
    const double plane_height = glm::dot(n, offset);
    const double t2 = std::max(0.0, buffer[k].distance_squared - plane_height * plane_height);
    const double rho = options_.disc_scale * radii_[i];
    const double t = std::sqrt(t2);
    const double outside = t > rho ? t - rho : 0.0;
    best = std::min(best, std::sqrt(plane_height * plane_height + outside * outside));
    if (!with_sign) continue;
    // eps keeps the weights of a neighbour at p itself finite.
    const double dist2 = buffer[k].distance_squared + 0.05 * radii_[i] * radii_[i];
    vote += plane_height / (std::sqrt(dist2) * dist2);
    if (t2 <= radii_[i] * radii_[i]) {
      // Height over the surfel's osculating sphere (tangent plane + curvature estimate):
      // its bias is far below the plain plane height's on curved parts.
      const double height = plane_height + 0.5 * curvature_[i] * t2;
      over_vote += height / (std::sqrt(dist2) * dist2);
    }
  }
  if (!with_sign || best == 0.0) return best;
  // Sign: the surfels whose splats p lies over decide; a single bad normal is outvoted by
  // the overlapping splats. Beside every splat (beyond an edge or a tip), the plain vote.
  const double decisive = over_vote != 0.0 ? over_vote : vote;
  return decisive < 0.0 ? -best : best;
}

double SurfelSdf::signed_distance(const Vec3& p) const { return evaluate(p, true); }
double SurfelSdf::unsigned_distance(const Vec3& p) const { return evaluate(p, false); }

} // namespace levelset::numerics
