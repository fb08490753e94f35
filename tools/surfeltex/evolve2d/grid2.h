#pragma once
/// @file grid2.h
/// @brief The 2D mode of `surfeltex evolve2d`: a dense, node-centred uniform grid of phi values
/// (double) with bilinear interpolation, plus helpers to build phi from closed curves. The 2D
/// counterpart of GridGeometry / LevelSet, used by Evolution2D.

#include <glm/vec2.hpp>

#include <functional>
#include <vector>

namespace surfeltex::evolve2d {

using Vec2 = glm::dvec2;
using Index2 = glm::ivec2;

/// Geometry of a 2D grid: node (i, j) sits at origin + spacing * (i, j); i runs fastest.
struct GridGeometry2 {
  Vec2 origin{0.0};
  double spacing = 1.0;
  Index2 dims{0};
  [[nodiscard]] Vec2 node_to_world(const Index2& ij) const { return origin + spacing * Vec2(ij); }
  [[nodiscard]] Vec2 world_to_index(const Vec2& p) const { return (p - origin) / spacing; }
  [[nodiscard]] bool contains(const Index2& ij) const {
    return ij.x >= 0 && ij.y >= 0 && ij.x < dims.x && ij.y < dims.y;
  }
};

/// Dense 2D field of phi values.
class Grid2 {
public:
  Grid2() = default;
  /// Throws std::invalid_argument for non-positive dims or spacing.
  Grid2(const GridGeometry2& geometry, double fill);
  [[nodiscard]] const GridGeometry2& geometry() const { return geometry_; }
  [[nodiscard]] std::vector<double>& values() { return values_; }
  [[nodiscard]] const std::vector<double>& values() const { return values_; }
  [[nodiscard]] std::size_t index(int i, int j) const { return std::size_t(j) * std::size_t(geometry_.dims.x) + std::size_t(i); }
  [[nodiscard]] double& at(int i, int j) { return values_[index(i, j)]; }
  /// Value at (i, j) with indices clamped to the grid (constant extrapolation).
  [[nodiscard]] double clamped(int i, int j) const;
  /// Bilinear interpolation at world point p.
  [[nodiscard]] double value(const Vec2& p) const;
  /// Bilinear interpolation of central-difference node gradients.
  [[nodiscard]] Vec2 gradient(const Vec2& p) const;
  /// Curvature kappa = div(grad phi / |grad phi|) at a node (central differences, 1/R on a circle).
  [[nodiscard]] double node_curvature(int i, int j) const;

private:
  GridGeometry2 geometry_{};
  std::vector<double> values_;
};

/// phi(x) = f(x) at every node.
[[nodiscard]] Grid2 grid_from_function(const GridGeometry2& geometry, const std::function<double(const Vec2&)>& f);

/// Signed distance to a closed polygon (negative inside, by the even-odd rule), exact.
[[nodiscard]] double polygon_signed_distance(const std::vector<Vec2>& polygon, const Vec2& p);
/// Grid of the signed distance to a closed polygon.
[[nodiscard]] Grid2 grid_from_polygon(const GridGeometry2& geometry, const std::vector<Vec2>& polygon);

/// A star-shaped closed curve r(theta) = radius * (1 + amplitude * cos(arms * theta)), sampled at n points.
[[nodiscard]] std::vector<Vec2> star_curve(const Vec2& center, double radius, double amplitude, int arms, int n = 720);
/// A circle sampled at n points.
[[nodiscard]] std::vector<Vec2> circle_curve(const Vec2& center, double radius, int n = 720);

/// Segments of the zero contour (marching squares with linear interpolation), each a pair of points.
[[nodiscard]] std::vector<std::pair<Vec2, Vec2>> zero_contour(const Grid2& phi);
/// Area where phi < 0: smoothed Heaviside (width 1.5 h) summed over nodes.
[[nodiscard]] double enclosed_area(const Grid2& phi);
/// Zero crossings along grid edges (cubic through the 4 nodes along the edge, linear at the border).
[[nodiscard]] std::vector<Vec2> zero_crossings(const Grid2& phi);
/// Number of 8-connected components of the inside (inside = true) or 4-connected components
/// of the outside (the grid's border counts as outside).
[[nodiscard]] int count_components(const Grid2& phi, bool inside);

} // namespace surfeltex::evolve2d
