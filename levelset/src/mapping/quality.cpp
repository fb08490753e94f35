// Quality measures of a spherical parameterization: coverage, local fold-overs, mesh flips
// and distortion.
#include "levelset/mapping/quality.h"

#include "levelset/surfels/neighbor_query.h"
#include "levelset/base/parallel.h"
#include "levelset/numerics/surfel_tracker.h"
#include "sphere_detail.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace levelset::mapping {
namespace {

using detail::orthogonal;
using detail::valid_direction;

/// Angle of (q - p) in the tangent plane at p with unit normal n.
double tangent_angle(const Vec3& p, const Vec3& n, const Vec3& e1, const Vec3& e2, const Vec3& q) {
  Vec3 v = q - p;
  v -= glm::dot(v, n) * n;
  return std::atan2(glm::dot(v, e2), glm::dot(v, e1));
}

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

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / double(v.size());
}

/// A triangle whose height is under 1e-5 of its longest side has three collinear vertices up to
/// the rounding of the file's coordinates (triceratops has two, a vertex at the midpoint of the
/// opposite side, printed to 6 digits; the flattest of any other of the ten models' triangles
/// is 3e-3): it has no orientation to keep, nor angles or area to distort.
bool degenerate(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& normal) {
  constexpr double kMinHeight = 1e-5;
  const double longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
  return !(glm::length(normal) > kMinHeight * longest * longest);
}

} // namespace

std::size_t coincident_directions(const std::vector<Vec3>& directions, const std::vector<Vec3>& positions) {
  if (!positions.empty() && positions.size() != directions.size())
    throw std::invalid_argument("coincident directions: " + std::to_string(directions.size()) + " directions but " +
                                std::to_string(positions.size()) + " positions");
  std::vector<Vec3> points; // the mapped ones: a NaN has no place in the KD-tree
  std::vector<std::size_t> surfel;
  for (std::size_t i = 0; i < directions.size(); ++i)
    if (valid_direction(directions[i])) {
      points.push_back(directions[i]);
      surfel.push_back(i);
    }
  std::vector<std::uint8_t> coincident(points.size(), 0);
  for (const CoincidentPair& pair : find_coincident(points, 0.0))
    if (positions.empty() || positions[surfel[pair.first]] != positions[surfel[pair.second]])
      coincident[pair.first] = coincident[pair.second] = 1;
  return std::size_t(std::count(coincident.begin(), coincident.end(), std::uint8_t{1}));
}

TriangleMesh read_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open OFF file");
  TriangleMesh mesh;
  std::string line;
  std::size_t line_no = 0;
  auto next_line = [&](std::istringstream& ss) {
    while (std::getline(in, line)) {
      ++line_no;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      ss.clear();
      ss.str(line);
      return true;
    }
    return false;
  };
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": " + what);
  };
  std::istringstream ss;
  if (!next_line(ss)) fail("empty file, expected OFF");
  std::string magic;
  ss >> magic;
  if (magic != "OFF") fail("expected 'OFF', found '" + magic + "'");
  long long nv = -1, nf = -1, ne = 0;
  if (!(ss >> nv)) {
    if (!next_line(ss)) fail("missing vertex/face counts");
    ss >> nv;
  }
  if (!(ss >> nf >> ne) || nv < 0 || nf < 0) fail("bad vertex/face counts");
  if (nv > 100'000'000 || nf > 200'000'000) fail("implausible vertex/face counts");
  mesh.vertices.reserve(std::size_t(nv));
  for (long long i = 0; i < nv; ++i) {
    if (!next_line(ss)) fail("file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    Vec3 p;
    if (!(ss >> p.x >> p.y >> p.z)) fail("expected 3 vertex coordinates");
    mesh.vertices.push_back(p);
  }
  mesh.triangles.reserve(std::size_t(nf));
  for (long long f = 0; f < nf; ++f) {
    if (!next_line(ss)) fail("file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    long long k = 0;
    if (!(ss >> k) || k < 3) fail("face with fewer than 3 vertices");
    std::vector<std::size_t> idx;
    for (long long j = 0; j < k; ++j) {
      long long v = -1;
      if (!(ss >> v) || v < 0 || v >= nv) fail("face vertex index missing or out of range");
      idx.push_back(std::size_t(v));
    }
    for (std::size_t j = 1; j + 1 < idx.size(); ++j) mesh.triangles.push_back({idx[0], idx[j], idx[j + 1]});
  }
  return mesh;
}

MeshQuality measure_mesh_quality(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                                 const std::vector<Vec3>& directions) {
  const std::size_t n = mesh.vertices.size();
  if (directions.size() != n || (!normals.empty() && normals.size() != n))
    throw std::invalid_argument("mesh has " + std::to_string(n) + " vertices but the model has " +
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
  if (q.triangles > q.degenerate) q.flipped_fraction = double(q.flipped) / double(q.triangles - q.degenerate);
  q.angle_distortion_mean = mean(angle_err);
  q.angle_distortion_p95 = percentile(angle_err, 0.95);
  q.area_distortion_mean = mean(area_err);
  q.area_distortion_p95 = percentile(area_err, 0.95);
  return q;
}

QualityReport measure_quality(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                              const std::vector<Vec3>& directions, const TriangleMesh* mesh,
                              const QualityOptions& options, Interrupter* interrupter) {
  const std::size_t n = positions.size();
  if (normals.size() != n || directions.size() != n)
    throw std::invalid_argument("measure_quality: " + std::to_string(n) + " positions, " +
                                std::to_string(normals.size()) + " normals, " + std::to_string(directions.size()) +
                                " directions");
  if (interrupter != nullptr) interrupter->start("quality");
  QualityReport r;
  r.surfels = n;
  r.neighbours = std::max(options.neighbours, 3);
  for (const Vec3& d : directions)
    if (valid_direction(d)) ++r.mapped;
  r.coincident = coincident_directions(directions);

  if (n > std::size_t(r.neighbours)) {
    const NeighborQuery tree{std::span<const Vec3>(positions)};
    std::vector<std::uint8_t> folded(n, 0);
    detail::for_each_surfel(n, interrupter, [&](std::size_t i) {
      {
        std::vector<Neighbor> nn;
        tree.knn(positions[i], std::size_t(r.neighbours) + 1, nn);
        // Tangent plane of the neighbourhood (mean normal), not of the surfel alone: at a sharp
        // edge the surfel's own plane would fold the other face over and count a false fold.
        Vec3 mean_normal = normals[i];
        for (const Neighbor& nb : nn) mean_normal += normals[nb.index];
        const Vec3 ns = glm::length(mean_normal) > 1e-12 ? glm::normalize(mean_normal) : glm::normalize(normals[i]);
        const Vec3 e1 = orthogonal(ns), e2 = glm::cross(ns, e1);
        const Vec3& d = directions[i];
        const Vec3 f1 = orthogonal(d), f2 = glm::cross(d, f1);
        std::vector<std::pair<double, double>> order; // (surface angle, sphere angle)
        for (const Neighbor& nb : nn) {
          if (nb.index == i || nb.distance_squared <= 0.0) continue;
          order.emplace_back(tangent_angle(positions[i], ns, e1, e2, positions[nb.index]),
                             tangent_angle(d, d, f1, f2, directions[nb.index]));
        }
        if (order.size() < 3) return;
        std::sort(order.begin(), order.end());
        // In surface order the sphere angles must increase cyclically: exactly one descent.
        int descents = 0;
        for (std::size_t k = 0; k < order.size(); ++k)
          if (order[(k + 1) % order.size()].second < order[k].second) ++descents;
        if (descents != 1) folded[i] = 1;
      }
    });
    for (std::uint8_t f : folded) r.local_foldovers += f;
  }
  if (mesh != nullptr) r.mesh = measure_mesh_quality(*mesh, normals, directions);
  if (interrupter != nullptr) interrupter->end();
  return r;
}

} // namespace levelset::mapping
