#include "levelset/numerics/grid_bounds.h"
#include "levelset/base/error.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace levelset::numerics {

std::string to_string(SpacingSource source) {
  switch (source) {
  case SpacingSource::VoxelSize: return "voxel-size";
  case SpacingSource::Resolution: return "resolution";
  case SpacingSource::SurfelRadius: return "surfel-radius";
  case SpacingSource::MemoryBudget: return "memory-budget";
  case SpacingSource::StepBudget: return "step-budget";
  }
  return "unknown";
}

GridGeometry grid_around(const Vec3& lo, const Vec3& hi, double h, int margin) {
  if (!(h > 0.0) || !std::isfinite(h)) throw usage_error("grid_around: spacing must be positive");
  GridGeometry g;
  g.spacing = h;
  Index3 first, last;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(lo[a] / h) - margin;
    const double l = std::ceil(hi[a] / h) + margin;
    if (l - f + 1.0 > double(std::numeric_limits<int>::max() / 4))
      throw usage_error("grid_around: grid too large for the spacing");
    first[a] = int(f);
    last[a] = int(l);
  }
  g.origin = h * Vec3(first);
  g.dims = last - first + Index3(1);
  return g;
}

namespace {

double quantile(std::vector<double> values, double q) {
  q = std::clamp(q, 0.0, 1.0);
  const auto k = static_cast<std::size_t>(std::floor(q * double(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  return values[k];
}

} // namespace

GridBounds make_grid_bounds(std::span<const Vec3> positions, std::span<const double> radii,
                            const GridBoundsOptions& options) {
  if (positions.empty()) throw usage_error("grid bounds: no surfels");
  if (!radii.empty() && radii.size() != positions.size())
    throw usage_error("grid bounds: radii and positions differ in size");
  if (options.margin_voxels < 1) throw usage_error("grid bounds: margin_voxels must be >= 1");
  if (options.voxel_size < 0.0 || options.resolution < 0 || options.max_nodes <= 0 || options.max_cells < 0)
    throw usage_error("grid bounds: negative voxel size, resolution or budget");
  if (!(options.reach >= 0.0) || !std::isfinite(options.reach))
    throw usage_error("grid bounds: the reach must be a finite distance >= 0");

  GridBounds out;
  out.box_min = Vec3(std::numeric_limits<double>::infinity());
  out.box_max = -out.box_min;
  Vec3 weighted{0.0};
  double weight_sum = 0.0;
  double max_radius = 0.0;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Vec3& p = positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw usage_error("grid bounds: non-finite surfel position");
    double r = 1.0;
    if (!radii.empty()) {
      r = radii[i];
      if (!(r > 0.0) || !std::isfinite(r)) throw usage_error("grid bounds: surfel radius must be positive");
      max_radius = std::max(max_radius, r);
    }
    out.box_min = glm::min(out.box_min, p);
    out.box_max = glm::max(out.box_max, p);
    weighted += r * r * p;
    weight_sum += r * r;
  }
  out.centroid = weighted / weight_sum;
  double far2 = 0.0;
  for (const Vec3& p : positions) {
    const Vec3 d = p - out.centroid;
    far2 = std::max(far2, glm::dot(d, d));
  }
  out.bounding_radius = std::sqrt(far2) + max_radius;

  const Vec3 extent = out.box_max - out.box_min;
  const double longest = std::max({extent.x, extent.y, extent.z});

  double h = 0.0;
  bool may_coarsen = false;
  if (options.voxel_size > 0.0) {
    h = options.voxel_size;
    out.spacing_source = SpacingSource::VoxelSize;
  } else if (options.resolution > 0) {
    if (!(longest > 0.0)) throw usage_error("grid bounds: degenerate bounding box");
    h = longest / options.resolution;
    out.spacing_source = SpacingSource::Resolution;
  } else {
    if (radii.empty()) throw usage_error("grid bounds: radii needed for the default spacing");
    if (!(options.spacing_factor > 0.0)) throw usage_error("grid bounds: spacing_factor must be positive");
    h = options.spacing_factor * quantile(std::vector<double>(radii.begin(), radii.end()),
                                          options.radius_percentile);
    out.spacing_source = SpacingSource::SurfelRadius;
    may_coarsen = true;
  }

  // The domain: bounding box united with the bounding sphere about the centroid, grown by the reach.
  const double radius = out.bounding_radius + options.reach;
  const Vec3 lo = glm::min(out.box_min, out.centroid - Vec3(radius));
  const Vec3 hi = glm::max(out.box_max, out.centroid + Vec3(radius));
  if (may_coarsen && options.max_cells > 0) {
    const Vec3 span = hi - lo;
    const double floor_h = std::max({span.x, span.y, span.z}) / double(options.max_cells);
    if (h < floor_h) {
      h = floor_h;
      out.spacing_source = SpacingSource::StepBudget;
    }
  }
  for (;;) {
    out.geometry = grid_around(lo, hi, h, options.margin_voxels);
    if (out.geometry.node_count() <= options.max_nodes) break;
    if (!may_coarsen)
      throw usage_error("grid bounds: the requested spacing needs " +
                                  std::to_string(out.geometry.node_count()) +
                                  " nodes, more than the budget of " +
                                  std::to_string(options.max_nodes));
    // Coarsen by the cube root of the excess (plus a little), then re-check.
    const double excess = double(out.geometry.node_count()) / double(options.max_nodes);
    h *= std::cbrt(excess) * 1.01;
    out.spacing_source = SpacingSource::MemoryBudget;
  }
  return out;
}

} // namespace levelset::numerics
