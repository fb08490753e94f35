#include "levelset/surfels/cloud.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "levelset/surfels/neighbor_query.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace levelset::surfels {

void SurfelCloud::validate() const {
  const std::size_t n = size();
  if (normals.size() != n || radii.size() != n || (!colours.empty() && colours.size() != n))
    throw bad_input("surfel arrays differ in size: " + std::to_string(n) + " positions, " +
                    std::to_string(normals.size()) + " normals, " + std::to_string(radii.size()) + " radii, " +
                    std::to_string(colours.size()) + " colours");
}

std::vector<double> estimate_radii(std::span<const Vec3> positions, int k) {
  std::vector<double> radii(positions.size(), 1.0);
  if (positions.size() < 2) return radii;
  const NeighborQuery tree(positions);
  const std::size_t kk = std::min<std::size_t>(std::size_t(std::max(k, 1)) + 1, positions.size());
  parallel_for(0, std::int64_t(positions.size()), 1024, [&](std::int64_t i) {
    std::vector<Neighbor> nn;
    tree.knn(positions[std::size_t(i)], kk, nn);
    radii[std::size_t(i)] = nn.empty() ? 0.0 : 0.8 * std::sqrt(nn.back().distance_squared);
  });
  return radii;
}

void complete_radii(SurfelCloud& cloud) {
  const std::size_t n = cloud.size();
  cloud.radii.resize(n, 0.0);
  if (std::all_of(cloud.radii.begin(), cloud.radii.end(), [](double r) { return r > 0.0; })) return;
  const std::vector<double> estimates = estimate_radii(cloud.positions);
  for (std::size_t i = 0; i < n; ++i)
    if (!(cloud.radii[i] > 0.0)) cloud.radii[i] = estimates[i];
  double smallest = std::numeric_limits<double>::infinity();
  for (double r : cloud.radii)
    if (r > 0.0) smallest = std::min(smallest, r);
  if (!std::isfinite(smallest)) smallest = 1.0;
  for (double& r : cloud.radii)
    if (!(r > 0.0)) r = smallest;
}

} // namespace levelset::surfels
