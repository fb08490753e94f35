// Quality measures of a spherical parameterization: coverage, folds, coincident directions,
// mesh flips and distortion.
#include "levelset/spheremap/quality.h"

#include "levelset/base/error.h"
#include "levelset/numerics/surfel_tracker.h"
#include "sphere_detail.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace levelset::spheremap {
namespace {

using detail::valid_direction;

double corner_angle(const Vec3& a, const Vec3& b, const Vec3& c) { // angle at a
  const Vec3 u = b - a, v = c - a;
  const double lu = glm::length(u), lv = glm::length(v);
  if (!(lu > 0.0) || !(lv > 0.0)) return 0.0;
  return std::acos(std::clamp(glm::dot(u, v) / (lu * lv), -1.0, 1.0));
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = std::size_t(std::clamp(q * double(v.size() - 1), 0.0, double(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / double(v.size());
}

/// A triangle whose height is under 1e-5 of its longest side has three collinear vertices up to
/// the rounding of the file's coordinates (a vertex at the midpoint of the opposite side,
/// printed to 6 digits): it has no orientation to keep, nor angles or area to distort.
bool degenerate(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& normal) {
  constexpr double kMinHeight = 1e-5;
  const double longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
  return !(glm::length(normal) > kMinHeight * longest * longest);
}

} // namespace

std::vector<std::uint8_t> find_folds(const surfelgraph::SurfaceFans& fans, const std::vector<Vec3>& directions) {
  const std::size_t n = fans.size();
  if (directions.size() != n)
    throw bad_input("find_folds: " + std::to_string(n) + " fans but " + std::to_string(directions.size()) +
                    " directions");
  std::vector<std::uint8_t> invalid(n, 0);
  for (std::size_t i = 0; i < n; ++i) invalid[i] = valid_direction(directions[i]) ? 0 : 1;
  std::vector<std::uint8_t> folded = invalid;
  for (const auto& t : fans.consensus) {
    const bool positive = detail::spherical_orientation(directions[t[0]], directions[t[1]], directions[t[2]]) > 0.0;
    if (positive && invalid[t[0]] == 0 && invalid[t[1]] == 0 && invalid[t[2]] == 0) continue;
    for (std::uint32_t v : t) folded[v] = 1;
  }
  return folded;
}

std::size_t count_folds(const surfelgraph::SurfaceFans& fans, const std::vector<Vec3>& directions) {
  const std::vector<std::uint8_t> folded = find_folds(fans, directions);
  return std::size_t(std::count(folded.begin(), folded.end(), std::uint8_t{1}));
}

std::size_t coincident_directions(const std::vector<Vec3>& directions, const std::vector<Vec3>& positions) {
  if (!positions.empty() && positions.size() != directions.size())
    throw bad_input("coincident directions: " + std::to_string(directions.size()) + " directions but " +
                    std::to_string(positions.size()) + " positions");
  std::vector<Vec3> points; // the mapped ones: a NaN has no place in the KD-tree
  std::vector<std::size_t> surfel;
  for (std::size_t i = 0; i < directions.size(); ++i)
    if (valid_direction(directions[i])) {
      points.push_back(directions[i]);
      surfel.push_back(i);
    }
  std::vector<std::uint8_t> coincident(points.size(), 0);
  for (const numerics::CoincidentPair& pair : numerics::find_coincident(points, 0.0))
    if (positions.empty() || positions[surfel[pair.first]] != positions[surfel[pair.second]])
      coincident[pair.first] = coincident[pair.second] = 1;
  return std::size_t(std::count(coincident.begin(), coincident.end(), std::uint8_t{1}));
}

MeshQuality measure_mesh_quality(const surfels::TriangleMesh& mesh, const std::vector<Vec3>& normals,
                                 const std::vector<Vec3>& directions) {
  const std::size_t n = mesh.vertices.size();
  if (directions.size() != n || (!normals.empty() && normals.size() != n))
    throw bad_input("mesh has " + std::to_string(n) + " vertices but the model has " +
                    std::to_string(directions.size()) + " surfels");
  MeshQuality q;
  q.triangles = mesh.triangles.size();
  if (q.triangles == 0) return q;
  double area_surface = 0.0, area_sphere = 0.0;
  std::vector<double> a_surf(q.triangles, 0.0), a_sph(q.triangles, 0.0);
  std::vector<double> angle_err;
  angle_err.reserve(3 * q.triangles);
  for (std::size_t t = 0; t < q.triangles; ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 &A = mesh.vertices[tri[0]], &B = mesh.vertices[tri[1]], &C = mesh.vertices[tri[2]];
    const Vec3 &a = directions[tri[0]], &b = directions[tri[1]], &c = directions[tri[2]];
    const Vec3 n_surf = glm::cross(B - A, C - A);
    const Vec3 n_sph = glm::cross(b - a, c - a);
    if (degenerate(A, B, C, n_surf)) {
      ++q.degenerate;
      continue;
    }
    if (!finite(a) || !finite(b) || !finite(c)) { // a NaN stored angle: no place on the sphere
      ++q.unmapped;
      continue;
    }
    // Orientation of the mesh triangle: against the surfel normals when given, else the
    // file's counter-clockwise-from-outside convention.
    double s_surf = 1.0;
    if (!normals.empty()) s_surf = glm::dot(n_surf, normals[tri[0]] + normals[tri[1]] + normals[tri[2]]) >= 0 ? 1 : -1;
    const double orientation = detail::spherical_orientation(a, b, c);
    if (orientation == 0.0) ++q.collapsed;
    else if (s_surf != (orientation > 0.0 ? 1.0 : -1.0)) ++q.flipped;
    a_surf[t] = 0.5 * glm::length(n_surf);
    a_sph[t] = 0.5 * glm::length(n_sph);
    area_surface += a_surf[t];
    area_sphere += a_sph[t];
    const double to_deg = 180.0 / std::numbers::pi;
    angle_err.push_back(std::abs(corner_angle(A, B, C) - corner_angle(a, b, c)) * to_deg);
    angle_err.push_back(std::abs(corner_angle(B, C, A) - corner_angle(b, c, a)) * to_deg);
    angle_err.push_back(std::abs(corner_angle(C, A, B) - corner_angle(c, a, b)) * to_deg);
  }
  std::vector<double> area_err;
  area_err.reserve(q.triangles);
  for (std::size_t t = 0; t < q.triangles; ++t) {
    const double fs = a_surf[t] / std::max(area_surface, 1e-300);
    const double fp = a_sph[t] / std::max(area_sphere, 1e-300);
    if (!(fs > 0.0) || !(fp > 0.0)) continue; // degenerate triangle: no finite ratio
    const double r = fp / fs;
    area_err.push_back(std::max(r, 1.0 / r));
  }
  if (q.triangles > q.degenerate + q.unmapped)
    q.flipped_fraction = double(q.flipped) / double(q.triangles - q.degenerate - q.unmapped);
  q.angle_distortion_mean = mean(angle_err);
  q.angle_distortion_p95 = percentile(angle_err, 0.95);
  if (!area_err.empty()) { // else no triangle measured: 1, the identity's
    q.area_distortion_mean = mean(area_err);
    q.area_distortion_p95 = percentile(area_err, 0.95);
  }
  return q;
}

QualityReport measure_quality(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                              const std::vector<Vec3>& directions, const surfels::TriangleMesh* mesh,
                              Interrupter* interrupter, const surfelgraph::SurfaceFans* fans) {
  const std::size_t n = positions.size();
  if (normals.size() != n || directions.size() != n)
    throw bad_input("measure_quality: " + std::to_string(n) + " positions, " + std::to_string(normals.size()) +
                    " normals, " + std::to_string(directions.size()) + " directions");
  if (interrupter != nullptr) interrupter->start("quality");
  QualityReport r;
  r.surfels = n;
  for (const Vec3& d : directions)
    if (valid_direction(d)) ++r.mapped;
  r.coincident = coincident_directions(directions);
  if (fans != nullptr) {
    r.folded = count_folds(*fans, directions);
  } else {
    r.folded = count_folds(surfelgraph::build_surface_fans(positions, normals, {}, interrupter), directions);
  }
  if (mesh != nullptr) r.mesh = measure_mesh_quality(*mesh, normals, directions);
  if (interrupter != nullptr) interrupter->end();
  return r;
}

bool QualityReport::one_to_one() const {
  return mapped == surfels && folded == 0 && coincident == 0 && (!mesh || (mesh->flipped == 0 && mesh->collapsed == 0));
}

std::string QualityReport::summary() const {
  std::string s = "mapped " + std::to_string(mapped) + "/" + std::to_string(surfels) + " surfels, " +
                  std::to_string(folded) + " folded";
  if (coincident > 0) s += ", " + std::to_string(coincident) + " surfels on another's direction";
  if (mesh) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "; mesh: %zu/%zu triangles flipped (%.4f%%), angle distortion mean %.2f deg p95 %.2f deg, "
                  "area distortion mean %.3f p95 %.3f",
                  mesh->flipped, mesh->triangles - mesh->degenerate, 100.0 * mesh->flipped_fraction,
                  mesh->angle_distortion_mean, mesh->angle_distortion_p95, mesh->area_distortion_mean,
                  mesh->area_distortion_p95);
    s += buf;
    if (mesh->collapsed > 0) s += ", " + std::to_string(mesh->collapsed) + " triangles collapsed";
    if (mesh->degenerate > 0) s += " (" + std::to_string(mesh->degenerate) + " degenerate triangles not measured)";
  }
  return s;
}

} // namespace levelset::spheremap
