#include "evolve2d/grid2.h"

#include "levelset/numerics/edge_root.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

namespace surfeltex::evolve2d {

Grid2::Grid2(const GridGeometry2& geometry, double fill) : geometry_(geometry) {
  if (geometry.dims.x < 2 || geometry.dims.y < 2) throw std::invalid_argument("Grid2: need at least 2x2 nodes");
  if (!(geometry.spacing > 0.0)) throw std::invalid_argument("Grid2: spacing must be positive");
  values_.assign(std::size_t(geometry.dims.x) * std::size_t(geometry.dims.y), fill);
}

double Grid2::clamped(int i, int j) const {
  i = std::clamp(i, 0, geometry_.dims.x - 1);
  j = std::clamp(j, 0, geometry_.dims.y - 1);
  return values_[index(i, j)];
}

double Grid2::value(const Vec2& p) const {
  const Vec2 q = geometry_.world_to_index(p);
  const Vec2 fl = glm::floor(q);
  const int i = int(fl.x), j = int(fl.y);
  const double fx = q.x - fl.x, fy = q.y - fl.y;
  return (1 - fx) * (1 - fy) * clamped(i, j) + fx * (1 - fy) * clamped(i + 1, j) + (1 - fx) * fy * clamped(i, j + 1) +
         fx * fy * clamped(i + 1, j + 1);
}

Vec2 Grid2::gradient(const Vec2& p) const {
  const Vec2 q = geometry_.world_to_index(p);
  const Vec2 fl = glm::floor(q);
  const int i0 = int(fl.x), j0 = int(fl.y);
  const double fx = q.x - fl.x, fy = q.y - fl.y, s = 0.5 / geometry_.spacing;
  Vec2 g(0.0);
  for (int c = 0; c < 4; ++c) {
    const int i = i0 + (c & 1), j = j0 + (c >> 1);
    const double w = ((c & 1) ? fx : 1 - fx) * ((c >> 1) ? fy : 1 - fy);
    g += w * s * Vec2(clamped(i + 1, j) - clamped(i - 1, j), clamped(i, j + 1) - clamped(i, j - 1));
  }
  return g;
}

double Grid2::node_curvature(int i, int j) const {
  const double h = geometry_.spacing, c = clamped(i, j);
  const double px = (clamped(i + 1, j) - clamped(i - 1, j)) / (2 * h), py = (clamped(i, j + 1) - clamped(i, j - 1)) / (2 * h);
  const double pxx = (clamped(i + 1, j) - 2 * c + clamped(i - 1, j)) / (h * h);
  const double pyy = (clamped(i, j + 1) - 2 * c + clamped(i, j - 1)) / (h * h);
  const double pxy = (clamped(i + 1, j + 1) - clamped(i + 1, j - 1) - clamped(i - 1, j + 1) + clamped(i - 1, j - 1)) / (4 * h * h);
  const double g2 = px * px + py * py;
  if (g2 < 1e-24) return 0.0;
  return (pxx * py * py - 2 * px * py * pxy + pyy * px * px) / std::pow(g2, 1.5);
}

Grid2 grid_from_function(const GridGeometry2& geometry, const std::function<double(const Vec2&)>& f) {
  Grid2 g(geometry, 0.0);
  for (int j = 0; j < geometry.dims.y; ++j)
    for (int i = 0; i < geometry.dims.x; ++i) g.at(i, j) = f(geometry.node_to_world(Index2(i, j)));
  return g;
}

double polygon_signed_distance(const std::vector<Vec2>& polygon, const Vec2& p) {
  if (polygon.size() < 3) throw std::invalid_argument("polygon_signed_distance: need at least 3 points");
  double d2 = std::numeric_limits<double>::infinity();
  bool inside = false;
  for (std::size_t k = 0, n = polygon.size(); k < n; ++k) {
    const Vec2 a = polygon[k], b = polygon[(k + 1) % n];
    const Vec2 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    const Vec2 e = p - (a + t * ab);
    d2 = std::min(d2, glm::dot(e, e));
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * ab.x / ab.y) inside = !inside;
  }
  const double d = std::sqrt(d2);
  return inside ? -d : d;
}

Grid2 grid_from_polygon(const GridGeometry2& geometry, const std::vector<Vec2>& polygon) {
  return grid_from_function(geometry, [&](const Vec2& p) { return polygon_signed_distance(polygon, p); });
}

std::vector<Vec2> star_curve(const Vec2& center, double radius, double amplitude, int arms, int n) {
  if (n < 3 || arms < 0 || !(radius > 0.0) || !(std::abs(amplitude) < 1.0))
    throw std::invalid_argument("star_curve: need n >= 3, arms >= 0, radius > 0, |amplitude| < 1");
  std::vector<Vec2> pts;
  pts.resize(std::size_t(n));
  for (int k = 0; k < n; ++k) {
    const double t = 2 * M_PI * k / n, r = radius * (1 + amplitude * std::cos(arms * t));
    pts[std::size_t(k)] = center + r * Vec2(std::cos(t), std::sin(t));
  }
  return pts;
}

std::vector<Vec2> circle_curve(const Vec2& center, double radius, int n) { return star_curve(center, radius, 0.0, 0, n); }

std::vector<std::pair<Vec2, Vec2>> zero_contour(const Grid2& phi) {
  const GridGeometry2& g = phi.geometry();
  std::vector<std::pair<Vec2, Vec2>> segments;
  auto v = [&](int i, int j) { return phi.values()[phi.index(i, j)]; };
  auto cross = [&](Index2 a, Index2 b) {
    const double fa = v(a.x, a.y), fb = v(b.x, b.y), t = fa / (fa - fb);
    return g.node_to_world(a) + t * (g.node_to_world(b) - g.node_to_world(a));
  };
  for (int j = 0; j + 1 < g.dims.y; ++j)
    for (int i = 0; i + 1 < g.dims.x; ++i) {
      const Index2 c[4] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
      Vec2 pts[4];
      int n = 0;
      for (int e = 0; e < 4; ++e) {
        const Index2 a = c[e], b = c[(e + 1) % 4];
        if ((v(a.x, a.y) < 0) != (v(b.x, b.y) < 0)) pts[n++] = cross(a, b);
      }
      if (n == 2) segments.emplace_back(pts[0], pts[1]);
      if (n == 4) {
        const double centre = 0.25 * (v(i, j) + v(i + 1, j) + v(i + 1, j + 1) + v(i, j + 1));
        const bool first_inside = v(i, j) < 0;
        if ((centre < 0) == first_inside) {
          segments.emplace_back(pts[0], pts[1]);
          segments.emplace_back(pts[2], pts[3]);
        } else {
          segments.emplace_back(pts[3], pts[0]);
          segments.emplace_back(pts[1], pts[2]);
        }
      }
    }
  return segments;
}

double enclosed_area(const Grid2& phi) {
  const double h = phi.geometry().spacing, eps = 1.5 * h;
  double s = 0.0;
  for (double v : phi.values()) {
    const double x = -v;
    if (x <= -eps) continue;
    s += x >= eps ? 1.0 : 0.5 * (1.0 + x / eps + std::sin(M_PI * x / eps) / M_PI);
  }
  return s * h * h;
}

std::vector<Vec2> zero_crossings(const Grid2& phi) {
  const GridGeometry2& g = phi.geometry();
  std::vector<Vec2> out;
  for (int j = 0; j < g.dims.y; ++j)
    for (int i = 0; i < g.dims.x; ++i) {
      const double a = phi.values()[phi.index(i, j)];
      if (i + 1 < g.dims.x) {
        const double b = phi.values()[phi.index(i + 1, j)];
        const bool cubic = i > 0 && i + 2 < g.dims.x;
        if ((a < 0) != (b < 0))
          out.push_back(g.node_to_world(Index2(i, j)) +
                        Vec2(levelset::numerics::edge_root(phi.clamped(i - 1, j), a, b, phi.clamped(i + 2, j), cubic) * g.spacing, 0.0));
      }
      if (j + 1 < g.dims.y) {
        const double b = phi.values()[phi.index(i, j + 1)];
        const bool cubic = j > 0 && j + 2 < g.dims.y;
        if ((a < 0) != (b < 0))
          out.push_back(g.node_to_world(Index2(i, j)) +
                        Vec2(0.0, levelset::numerics::edge_root(phi.clamped(i, j - 1), a, b, phi.clamped(i, j + 2), cubic) * g.spacing));
      }
    }
  return out;
}

int count_components(const Grid2& phi, bool inside) {
  const Index2 d = phi.geometry().dims;
  std::vector<int> label(phi.values().size(), -1);
  auto member = [&](std::size_t k) { return (phi.values()[k] < 0) == inside; };
  int count = 0;
  bool exterior_counted = false;
  for (std::size_t start = 0; start < label.size(); ++start) {
    if (label[start] >= 0 || !member(start)) continue;
    bool touches_border = false;
    std::deque<std::size_t> queue{start};
    label[start] = count;
    while (!queue.empty()) {
      const std::size_t k = queue.front();
      queue.pop_front();
      const int i = int(k % std::size_t(d.x)), j = int(k / std::size_t(d.x));
      if (i == 0 || j == 0 || i == d.x - 1 || j == d.y - 1) touches_border = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || (!inside && dx != 0 && dy != 0)) continue;
          const int a = i + dx, b = j + dy;
          if (a < 0 || b < 0 || a >= d.x || b >= d.y) continue;
          const std::size_t m = phi.index(a, b);
          if (label[m] < 0 && member(m)) {
            label[m] = count;
            queue.push_back(m);
          }
        }
    }
    // outside components touching the border are all one (joined through the exterior)
    if (!inside && touches_border) {
      if (exterior_counted) continue;
      exterior_counted = true;
    }
    ++count;
  }
  return count;
}

} // namespace surfeltex::evolve2d
