// Is the model one closed genus-0 surface? See surface_check.h.
#include "levelset/surfelgraph/surface_check.h"

#include "levelset/surfelgraph/surfel_graph.h"

#include <Eigen/Dense>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace levelset::surfelgraph {
namespace {

/// Union-find over the surfels.
class Components {
public:
  explicit Components(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::uint32_t(0)); }
  std::uint32_t root(std::uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = root(a), b = root(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

private:
  std::vector<std::uint32_t> parent_;
};

/// The part of the fan graph every surfel is in (the part's smallest surfel index).
std::vector<std::uint32_t> component_labels(const SurfaceFans& fans) {
  const std::size_t n = fans.size();
  Components parts(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = fans.offsets[i]; k < fans.offsets[i + 1]; ++k) parts.join(std::uint32_t(i), fans.members[k]);
  std::vector<std::uint32_t> label(n);
  for (std::size_t i = 0; i < n; ++i) label[i] = parts.root(std::uint32_t(i));
  return label;
}

/// The dimensions the positions span: the principal axes whose extent exceeds 1e-6 of the
/// largest one's.
Spread spread_of(const std::vector<Vec3>& positions) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Vec3& p : positions) mean += Eigen::Vector3d(p.x, p.y, p.z);
  mean /= double(std::max<std::size_t>(positions.size(), 1));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : positions) {
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - mean;
    cov += d * d.transpose();
  }
  const Eigen::Vector3d extent = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues().cwiseMax(0.0).cwiseSqrt();
  constexpr double kFlat = 1e-6;
  if (!(extent[2] > 0.0)) return Spread::Point;
  if (extent[1] <= kFlat * extent[2]) return Spread::Line;
  if (extent[0] <= kFlat * extent[2]) return Spread::Plane;
  return Spread::Volume;
}

std::string count(std::size_t n, const std::string& what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

} // namespace

std::string SurfaceCheck::summary() const {
  if (too_few()) return count(surfels, "surfel") + ": too few (at least " + std::to_string(min_surfels) + ")";
  if (spread == Spread::Point) return "all surfels on one spot";
  if (spread == Spread::Line) return "all surfels on a line";
  if (spread == Spread::Plane) return "all surfels on a plane";
  std::vector<std::string> found;
  if (components != 1) found.push_back(count(components, "component"));
  if (handles > 0) found.push_back("genus " + std::to_string(handles));
  if (holes > 0) found.push_back("open: " + count(boundary_edges, "boundary edge") + " in " + count(holes, "hole"));
  if (found.empty()) return "one closed genus-0 surface";
  std::string s = found.front();
  for (std::size_t k = 1; k < found.size(); ++k) s += ", " + found[k];
  return s;
}

SurfaceCheck check_surface(const SurfaceFans& fans, const std::vector<Vec3>& positions,
                           const std::vector<Vec3>& normals, const SurfaceCheckOptions& options,
                           Interrupter* interrupter, std::optional<PlanarSurfelGraph>* whole_graph) {
  SurfaceCheck c;
  c.surfels = positions.size();
  c.min_surfels = options.min_surfels;
  if (c.too_few()) return c;
  c.spread = spread_of(positions);
  if (c.spread != Spread::Volume) return c;
  const std::vector<std::uint32_t> label = component_labels(fans);
  std::vector<std::size_t> size(c.surfels, 0);
  for (const std::uint32_t l : label) ++size[l];
  const double min_part = options.min_component_fraction * double(c.surfels);
  std::uint32_t main_part = 0;
  for (std::size_t l = 0; l < c.surfels; ++l) {
    if (size[l] == 0) continue;
    if (double(size[l]) >= min_part && size[l] >= options.min_surfels) ++c.components, main_part = std::uint32_t(l);
    else c.stray_surfels += size[l];
  }
  if (c.components != 1) return c;
  PlanarSurfelGraph built;
  const SurfelGraphStats& stats = built.stats;
  std::vector<std::uint8_t> open_sided;
  std::vector<Vec3> rim_normals;
  auto graph = [&](const SurfaceFans& f, const std::vector<Vec3>& p, const std::vector<Vec3>& n) {
    rim_normals = n;
    open_sided.assign(f.size(), 0);
    for (std::size_t i = 0; i < f.size(); ++i)
      for (std::uint32_t k = f.offsets[i]; k < f.offsets[i + 1]; ++k) open_sided[i] |= std::uint8_t(f.closed[k] == 0);
    built.graph = planar_surfel_graph(f, p, n, interrupter, built.stats);
  };
  if (c.stray_surfels == 0) {
    graph(fans, positions, normals);
  } else { // the handle cuts need one connected graph: the main part's own
    std::vector<Vec3> part_positions, part_normals;
    for (std::size_t i = 0; i < c.surfels; ++i)
      if (label[i] == main_part) part_positions.push_back(positions[i]), part_normals.push_back(normals[i]);
    graph(build_surface_fans(part_positions, part_normals, {}, interrupter), part_positions, part_normals);
  }
  for (const std::uint32_t length : stats.cut_lengths) ++(length >= options.min_handle_cycle ? c.handles : c.small_handles);
  for (const FacePolygon& face : stats.polygons) {
    if (face.sides < options.min_hole_sides || face.roundness < options.min_hole_roundness) continue;
    std::size_t open = 0; // rim surfels whose own fan has an open side
    double facing = 0.0;  // mean |n . N| of the rim's normals against the face's
    for (const std::uint32_t v : face.rim) {
      open += std::size_t(open_sided[v]);
      facing += std::abs(glm::dot(glm::normalize(rim_normals[v]), face.normal)) / double(face.rim.size());
    }
    if (double(open) >= options.min_hole_open_rim * double(face.rim.size()) && facing <= options.max_hole_rim_facing)
      ++c.holes, c.boundary_edges += face.sides;
  }
  if (whole_graph != nullptr && c.stray_surfels == 0) *whole_graph = std::move(built);
  return c;
}

} // namespace levelset::surfelgraph
