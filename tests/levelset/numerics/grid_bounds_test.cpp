// Grid bounds: the domain holds the bounding sphere plus a margin; spacing precedence,
// robust radius statistic and the memory budget.
#include "levelset/numerics/grid_bounds.h"
#include "levelset/base/error.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace levelset::numerics {
namespace {

struct Cloud {
  std::vector<Vec3> positions;
  std::vector<double> radii;
};

// An elongated, off-centre box surface sample: its bounding sphere sticks out of the box.
Cloud box_cloud(double radius = 0.05) {
  Cloud c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    Vec3 p(3.0 + 4.0 * u(rng), -1.0 + u(rng), 2.0 + 0.5 * u(rng));
    c.positions.push_back(p);
    c.radii.push_back(radius);
  }
  return c;
}

TEST(GridBounds, DomainContainsBoundingSphereWithMargin) {
  const Cloud c = box_cloud();
  GridBoundsOptions options;
  options.margin_voxels = 3;
  const GridBounds b = make_grid_bounds(c.positions, c.radii, options);
  const GridGeometry& g = b.geometry;
  EXPECT_EQ(b.spacing_source, SpacingSource::SurfelRadius);
  EXPECT_NEAR(g.spacing, 0.7 * 0.05, 1e-12);
  for (const Vec3& p : c.positions) EXPECT_LE(glm::length(p - b.centroid), b.bounding_radius);
  const Vec3 lo = g.origin, hi = g.max_corner();
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(lo[a], b.centroid[a] - b.bounding_radius - 3 * g.spacing + 1e-9);
    EXPECT_GE(hi[a], b.centroid[a] + b.bounding_radius + 3 * g.spacing - 1e-9);
    EXPECT_LE(lo[a], b.box_min[a]);
    EXPECT_GE(hi[a], b.box_max[a]);
    // Not wastefully large: at most two extra nodes per side.
    EXPECT_GT(lo[a], b.centroid[a] - b.bounding_radius - 5 * g.spacing);
  }
  // The centroid of a uniform box sample is near the box centre.
  EXPECT_NEAR(b.centroid.x, 5.0, 0.1);
  EXPECT_NEAR(b.centroid.y, -0.5, 0.05);
}

TEST(GridBounds, NodesAlignedToSpacing) {
  const Cloud c = box_cloud();
  const GridBounds b = make_grid_bounds(c.positions, c.radii);
  for (int a = 0; a < 3; ++a) {
    const double k = b.geometry.origin[a] / b.geometry.spacing;
    EXPECT_NEAR(k, std::round(k), 1e-6);
  }
}

TEST(GridBounds, OneTinySurfelDoesNotShrinkTheSpacing) {
  Cloud c = box_cloud(0.05);
  c.radii[10] = 1e-6;
  const GridBounds b = make_grid_bounds(c.positions, c.radii);
  EXPECT_NEAR(b.geometry.spacing, 0.7 * 0.05, 1e-12);
}

TEST(GridBounds, VoxelSizeAndResolutionTakePrecedence) {
  const Cloud c = box_cloud();
  GridBoundsOptions options;
  options.voxel_size = 0.25;
  options.resolution = 10;
  GridBounds b = make_grid_bounds(c.positions, c.radii, options);
  EXPECT_EQ(b.spacing_source, SpacingSource::VoxelSize);
  EXPECT_DOUBLE_EQ(b.geometry.spacing, 0.25);
  options.voxel_size = 0.0;
  b = make_grid_bounds(c.positions, {}, options);
  EXPECT_EQ(b.spacing_source, SpacingSource::Resolution);
  EXPECT_NEAR(b.geometry.spacing, (b.box_max.x - b.box_min.x) / 10.0, 1e-12);
}

TEST(GridBounds, MemoryBudgetCoarsensHeuristicSpacing) {
  const Cloud c = box_cloud(0.001);
  GridBoundsOptions options;
  options.max_cells = 0; // the step budget alone would coarsen first
  options.max_nodes = 100000;
  const GridBounds b = make_grid_bounds(c.positions, c.radii, options);
  EXPECT_EQ(b.spacing_source, SpacingSource::MemoryBudget);
  EXPECT_LE(b.geometry.node_count(), options.max_nodes);
  EXPECT_GT(b.geometry.node_count(), options.max_nodes / 4);
  // An explicit spacing beyond the budget is an error, not silently changed.
  options.voxel_size = 0.001;
  EXPECT_THROW((void)make_grid_bounds(c.positions, c.radii, options), levelset::Error);
}

TEST(GridBounds, StepBudgetCapsTheHeuristicCellsAlongTheLongestAxis) {
  const Cloud c = box_cloud(0.001); // heuristic h = 0.0007: thousands of cells
  GridBoundsOptions options;
  options.max_cells = 64;
  options.margin_voxels = 2;
  const GridBounds b = make_grid_bounds(c.positions, c.radii, options);
  EXPECT_EQ(b.spacing_source, SpacingSource::StepBudget);
  EXPECT_EQ(to_string(b.spacing_source), "step-budget");
  const GridGeometry& g = b.geometry;
  const int longest = std::max({g.dims.x, g.dims.y, g.dims.z});
  // 64 cells over the domain (bounding sphere and box) plus the margins and the alignment
  // to multiples of h.
  EXPECT_GE(longest, 64 + 1);
  EXPECT_LE(longest, 64 + 1 + 2 * options.margin_voxels + 2);
  EXPECT_GT(g.spacing, 0.7 * 0.001);
  for (const Vec3& p : c.positions) {
    const Vec3 q = g.world_to_index(p);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(q[a], options.margin_voxels - 1e-9);
      EXPECT_LE(q[a], g.dims[a] - 1 - options.margin_voxels + 1e-9);
    }
  }
  // A heuristic spacing already coarser than the cap is kept; explicit spacings are never capped.
  const GridBounds coarse = make_grid_bounds(c.positions, std::vector<double>(c.radii.size(), 0.5), options);
  EXPECT_EQ(coarse.spacing_source, SpacingSource::SurfelRadius);
  EXPECT_NEAR(coarse.geometry.spacing, 0.35, 1e-12);
  options.voxel_size = 0.01;
  const GridBounds explicit_h = make_grid_bounds(c.positions, c.radii, options);
  EXPECT_EQ(explicit_h.spacing_source, SpacingSource::VoxelSize);
  EXPECT_DOUBLE_EQ(explicit_h.geometry.spacing, 0.01);
  options.voxel_size = 0.0;
  options.max_cells = -1;
  EXPECT_THROW((void)make_grid_bounds(c.positions, c.radii, options), levelset::Error);
}

TEST(GridBounds, ReachGrowsTheDomainAroundTheBoundingSphere) {
  const Cloud c = box_cloud();
  GridBoundsOptions options;
  options.voxel_size = 0.05;
  const GridBounds plain = make_grid_bounds(c.positions, c.radii, options);
  options.reach = 0.4;
  const GridBounds grown = make_grid_bounds(c.positions, c.radii, options);
  EXPECT_EQ(grown.geometry.spacing, plain.geometry.spacing);
  const double r = grown.bounding_radius + options.reach + options.margin_voxels * options.voxel_size;
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(grown.geometry.origin[a], grown.centroid[a] - r + 1e-9);
    EXPECT_GE(grown.geometry.max_corner()[a], grown.centroid[a] + r - 1e-9);
    EXPECT_LT(grown.geometry.origin[a], plain.geometry.origin[a]);
  }
  options.reach = -1.0;
  EXPECT_THROW((void)make_grid_bounds(c.positions, c.radii, options), levelset::Error);
}

TEST(GridBounds, RejectsBadInput) {
  const Cloud c = box_cloud();
  EXPECT_THROW((void)make_grid_bounds({}, {}), levelset::Error);
  std::vector<double> short_radii(c.radii.begin(), c.radii.begin() + 5);
  EXPECT_THROW((void)make_grid_bounds(c.positions, short_radii), levelset::Error);
  std::vector<double> bad = c.radii;
  bad[3] = -1.0;
  EXPECT_THROW((void)make_grid_bounds(c.positions, bad), levelset::Error);
  std::vector<Vec3> nan_points = c.positions;
  nan_points[0].x = std::nan("");
  EXPECT_THROW((void)make_grid_bounds(nan_points, c.radii), levelset::Error);
  EXPECT_THROW((void)make_grid_bounds(c.positions, {}), levelset::Error); // no radii, no h
  EXPECT_EQ(to_string(SpacingSource::MemoryBudget), "memory-budget");
}

} // namespace
} // namespace levelset::numerics
