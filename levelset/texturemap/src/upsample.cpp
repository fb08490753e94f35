// Surfel insertion where a surfel covers more than about a texel (see upsample.h).
#include "levelset/texturemap/upsample.h"

#include "levelset/base/error.h"
#include "levelset/base/parallel.h"
#include "levelset/surfels/neighbor_query.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

namespace levelset::texturemap {
namespace {

constexpr std::size_t kFitNeighbours = 12;      ///< the local fits and the Voronoi test
constexpr std::size_t kEnvelopeNeighbours = 24; ///< original splats that may overlap a cell
constexpr std::size_t kSpacingNeighbours = 6;   ///< the surfel spacing: median distance to these
constexpr std::size_t kCellNeighbours = 8;      ///< the cell lies within the farthest of these
constexpr std::size_t kMinFitNeighbours = 4;    ///< fewer on the surfel's side: no fit, no refinement
constexpr double kRadiusPerSpacing = 0.75;     ///< >= 1/sqrt 2: a disc covers its grid square
constexpr double kMinRefinement = 1.5;          ///< spacing / s below this: nothing inserted
constexpr double kHexagonArea = 0.866;          ///< a cell's area per squared spacing (hexagonal cells)
constexpr double kFarOverBudget = 4.0;          ///< an estimate this many times the budget is not counted
constexpr double kLiftMargin = 0.01;            ///< clearance above a coplanar splat, per spacing
constexpr double kFitSameSide = 0.9; ///< cos of the largest normal angle of a neighbour in the fits
constexpr double kSameSide = 0.5;    ///< ... at a crease, and of a splat in front
constexpr double kMaxLift = 0.1;     ///< largest move onto the splats' envelope, per spacing: beyond, a crease

/// Solves the n x n system a x = b (row-major, n <= 5) by Gaussian elimination with partial
/// pivoting. @return false if it is (nearly) singular.
template <std::size_t N>
bool solve(std::array<double, N * N> a, std::array<double, N>& b) {
  double scale = 0.0;
  for (const double v : a) scale = std::max(scale, std::abs(v));
  if (!(scale > 0.0)) return false;
  for (std::size_t c = 0; c < N; ++c) {
    std::size_t pivot = c;
    for (std::size_t r = c + 1; r < N; ++r)
      if (std::abs(a[r * N + c]) > std::abs(a[pivot * N + c])) pivot = r;
    if (std::abs(a[pivot * N + c]) < 1e-12 * scale) return false;
    if (pivot != c) {
      for (std::size_t k = 0; k < N; ++k) std::swap(a[c * N + k], a[pivot * N + k]);
      std::swap(b[c], b[pivot]);
    }
    for (std::size_t r = c + 1; r < N; ++r) {
      const double f = a[r * N + c] / a[c * N + c];
      for (std::size_t k = c; k < N; ++k) a[r * N + k] -= f * a[c * N + k];
      b[r] -= f * b[c];
    }
  }
  for (std::size_t c = N; c-- > 0;) {
    double v = b[c];
    for (std::size_t k = c + 1; k < N; ++k) v -= a[c * N + k] * b[k];
    b[c] = v / a[c * N + c];
  }
  return true;
}

/// Least-squares linear maps through the origin: values_j ~ a_j * du + b_j * dv.
template <typename T>
bool fit_linear(const std::vector<Vec2>& ab, const std::vector<T>& values, T& du, T& dv) {
  if (ab.size() < 2) return false;
  std::array<double, 4> m{};
  T ra(0.0), rb(0.0);
  for (std::size_t j = 0; j < ab.size(); ++j) {
    m[0] += ab[j].x * ab[j].x, m[1] += ab[j].x * ab[j].y, m[3] += ab[j].y * ab[j].y;
    ra += ab[j].x * values[j], rb += ab[j].y * values[j];
  }
  m[2] = m[1];
  const double det = m[0] * m[3] - m[1] * m[2];
  if (!(std::abs(det) > 1e-12 * (m[0] * m[3] + 1e-300))) return false;
  du = (m[3] * ra - m[1] * rb) / det;
  dv = (m[0] * rb - m[2] * ra) / det;
  return true;
}

/// The local surface of one original surfel: frame, height fit, interpolation slopes, cell.
struct Cell {
  bool refine = false;
  Vec3 t1{0.0}, t2{0.0}; ///< tangent axes; the normal is the surfel's
  std::array<double, 5> height{}; ///< z = h0 a + h1 b + h2 a^2 + h3 a b + h4 b^2
  Vec3 direction_du{0.0}, direction_dv{0.0};
  Vec2 uv_du{0.0}, uv_dv{0.0};
  double spacing = 0.0;     ///< the originals' spacing here
  double cell_radius = 0.0; ///< the cell lies within this distance (tangent plane)
  double step = 0.0;        ///< s_i before the budget's widening
  Vec2 uv_per_length{0.0};  ///< |du/dx|, |dv/dx|
  double texels_per_length = 0.0;
  std::vector<std::size_t> voronoi;  ///< nearest others (the Voronoi test)
  std::vector<std::size_t> envelope; ///< splats that may overlap the cell (itself included)
};

double height(const Cell& c, double a, double b) {
  const auto& h = c.height;
  return h[0] * a + h[1] * b + h[2] * a * a + h[3] * a * b + h[4] * b * b;
}

/// The fitted surface's normal at (a, b), with the surfel's normal n.
Vec3 fitted_normal(const Cell& c, const Vec3& n, double a, double b) {
  const auto& h = c.height;
  const double za = h[0] + 2.0 * h[2] * a + h[3] * b, zb = h[1] + h[3] * a + 2.0 * h[4] * b;
  return glm::normalize(n - za * c.t1 - zb * c.t2);
}

struct Inputs {
  const surfels::SurfelCloud& cloud;
  const spheremap::Parameterization& param;
  const SurfelMapping& mapping;
  const TextureSet& textures;
};

Cell make_cell(const Inputs& in, const surfels::NeighborQuery& tree, const std::vector<Vec2>& uv_per_length,
               const UpsampleOptions& options, std::size_t i) {
  Cell cell;
  const int id = in.mapping.texture[i];
  if (!in.textures.has(id)) return cell;
  const glm::ivec2 size = in.textures.size(id);
  cell.uv_per_length = uv_per_length[i];
  // One texel of area per inserted surfel: the geometric mean of the two directions' texel rates
  // (the larger alone would crowd surfels where the map stretches one way, near a pole).
  const double along_u = cell.uv_per_length.x * size.x, along_v = cell.uv_per_length.y * size.y;
  cell.texels_per_length = along_u > 0.0 && along_v > 0.0 ? std::sqrt(along_u * along_v) : std::max(along_u, along_v);
  if (!(cell.texels_per_length > 0.0) || !std::isfinite(cell.texels_per_length)) return cell;

  const auto& pos = in.cloud.positions;
  std::vector<surfels::Neighbor> nn;
  tree.knn(pos[i], kEnvelopeNeighbours + 1, nn);
  std::vector<double> distances;
  for (const surfels::Neighbor& nb : nn)
    if (nb.index != i) distances.push_back(std::sqrt(nb.distance_squared));
  if (distances.size() < kCellNeighbours) return cell;
  std::vector<double> nearest(distances.begin(), distances.begin() + kSpacingNeighbours);
  std::nth_element(nearest.begin(), nearest.begin() + kSpacingNeighbours / 2, nearest.end());
  cell.spacing = nearest[kSpacingNeighbours / 2];
  cell.cell_radius = distances[kCellNeighbours - 1];
  const double texel = 1.0 / cell.texels_per_length;
  cell.step = options.factor ? std::max(cell.spacing / *options.factor, texel) : texel;
  if (!(cell.spacing >= kMinRefinement * cell.step)) return cell;

  const Vec3 n = glm::normalize(in.cloud.normals[i]);
  const Vec3 helper = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  cell.t1 = glm::normalize(glm::cross(n, helper));
  cell.t2 = glm::cross(n, cell.t1);
  cell.envelope.push_back(i);
  for (const surfels::Neighbor& nb : nn) {
    if (nb.index == i) continue;
    cell.envelope.push_back(nb.index);
    if (cell.voronoi.size() < kFitNeighbours) cell.voronoi.push_back(nb.index);
  }
  std::vector<Vec2> ab;
  std::vector<double> z;
  std::vector<Vec3> direction_delta;
  std::vector<Vec2> uv_ab, uv_delta;
  // The fits take the neighbours facing nearly the same way (a smooth surface's). At a crease,
  // where too few do, the interpolations take those on the same side, and the inserted surfels
  // lie on the surfel's own splat, which is what a render shows there (a fit would round the
  // crease off below the splats of both sides).
  bool crease = false;
  for (const double same_side : {kFitSameSide, kSameSide}) {
    crease = same_side == kSameSide;
    ab.clear(), z.clear(), direction_delta.clear(), uv_ab.clear(), uv_delta.clear();
    for (const std::size_t j : cell.voronoi) {
      if (glm::dot(in.cloud.normals[j], n) < same_side) continue;
      const Vec3 d = pos[j] - pos[i];
      const Vec2 local(glm::dot(d, cell.t1), glm::dot(d, cell.t2));
      ab.push_back(local);
      z.push_back(glm::dot(d, n));
      direction_delta.push_back(in.param.directions[j] - in.param.directions[i]);
      if (in.mapping.texture[j] == in.mapping.texture[i] && in.mapping.anchored[j] != 0) {
        uv_ab.push_back(local);
        uv_delta.push_back(in.mapping.uv[j] - in.mapping.uv[i]);
      }
    }
    if (ab.size() >= kMinFitNeighbours) break;
  }
  // A surfel with too few neighbours on its side (a spike's tip) keeps its own splat alone: there
  // is nothing to interpolate.
  if (ab.size() < kMinFitNeighbours) return cell;
  // Height: a quadric through the surfel where the neighbours determine one, else a plane.
  std::array<double, 25> m{};
  std::array<double, 5> rhs{};
  for (std::size_t j = 0; j < ab.size(); ++j) {
    const double a = ab[j].x, b = ab[j].y;
    const std::array<double, 5> row{a, b, a * a, a * b, b * b};
    for (std::size_t r = 0; r < 5; ++r) {
      for (std::size_t c = 0; c < 5; ++c) m[r * 5 + c] += row[r] * row[c];
      rhs[r] += row[r] * z[j];
    }
  }
  if (crease) {
    cell.height = {};
  } else if (ab.size() >= 7 && solve<5>(m, rhs)) {
    cell.height = rhs;
  } else {
    std::array<double, 4> plane{m[0], m[1], m[5], m[6]};
    std::array<double, 2> slope{rhs[0], rhs[1]};
    if (solve<2>(plane, slope)) cell.height = {slope[0], slope[1], 0.0, 0.0, 0.0};
  }
  if (!fit_linear(ab, direction_delta, cell.direction_du, cell.direction_dv))
    cell.direction_du = cell.direction_dv = Vec3(0.0);
  if (in.mapping.anchored[i] != 0 && !fit_linear(uv_ab, uv_delta, cell.uv_du, cell.uv_dv))
    cell.uv_du = cell.uv_dv = Vec2(0.0);
  cell.refine = true;
  return cell;
}

/// How far along its normal an inserted surfel (centre p, normal m, radius r) must move to lie
/// in front of every original splat it overlaps.
double envelope_lift(const Inputs& in, const Cell& cell, const Vec3& p, const Vec3& m, double r, double margin) {
  double lift = 0.0;
  for (const std::size_t j : cell.envelope) {
    const Vec3& nj = in.cloud.normals[j];
    const double facing = glm::dot(m, nj);
    if (facing < kSameSide) continue;
    const Vec3 q = p - in.cloud.positions[j];
    const double above = glm::dot(q, nj);
    const double reach = in.cloud.radii[j] + r;
    if (glm::dot(q, q) - above * above > reach * reach) continue;
    const double tilt = glm::length(glm::cross(m, nj)); // the disc's rim dips by r sin(angle)
    lift = std::max(lift, (margin + r * tilt - above) / facing);
  }
  return lift;
}

/// The inserted surfels of cell i at spacing `step`, in grid order: fn(a, b, position, normal)
/// for grid offset (a, b), the position on the fit moved onto the splats' envelope. Where that
/// move is too long (a crease the fit rounds off), none: the originals cover it.
template <typename Fn>
void for_each_cell_point(const Inputs& in, const Cell& cell, std::size_t i, double step, Fn&& fn) {
  const auto& pos = in.cloud.positions;
  const Vec3 n = glm::normalize(in.cloud.normals[i]);
  const auto reach = int(std::floor(cell.cell_radius / step));
  for (int l = -reach; l <= reach; ++l)
    for (int k = -reach; k <= reach; ++k) {
      if (k == 0 && l == 0) continue; // the original itself
      const double a = k * step, b = l * step;
      if (a * a + b * b > cell.cell_radius * cell.cell_radius) continue;
      const Vec3 p = pos[i] + a * cell.t1 + b * cell.t2 + height(cell, a, b) * n;
      const double own = glm::dot(p - pos[i], p - pos[i]);
      bool mine = true;
      for (const std::size_t j : cell.voronoi) {
        const double other = glm::dot(p - pos[j], p - pos[j]);
        if (other < own || (other == own && j < i)) {
          mine = false;
          break;
        }
      }
      if (!mine) continue;
      const Vec3 normal = fitted_normal(cell, n, a, b);
      const double lift = envelope_lift(in, cell, p, normal, kRadiusPerSpacing * step, kLiftMargin * step);
      if (lift <= kMaxLift * cell.spacing) fn(a, b, p + lift * normal, normal);
    }
}

std::string number_text(double v) {
  std::array<char, 32> text{};
  const auto [end, ec] = std::to_chars(text.data(), text.data() + text.size(), v);
  return ec == std::errc() ? std::string(text.data(), end) : std::string("?");
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

} // namespace

std::optional<double> parse_upsample_factor(std::string_view text) {
  if (text == "auto") return std::nullopt;
  double factor = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, factor);
  const std::string range = "(1, " + std::to_string(int(kMaxUpsampleFactor)) + "]";
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(factor))
    throw usage_error("--upsample: expected auto or a number in " + range + ", got '" + std::string(text) + "'");
  if (!(factor > 1.0) || factor > kMaxUpsampleFactor)
    throw usage_error("--upsample: the factor must be in " + range + ", got " + std::string(text));
  return factor;
}

UpsampleResult upsample_surfels(const surfels::SurfelCloud& cloud, const spheremap::Parameterization& param,
                                const SurfelMapping& mapping, const TextureSet& textures,
                                const UpsampleOptions& options, Interrupter* interrupter) {
  const std::size_t n = cloud.size();
  if (param.size() != n || mapping.uv.size() != n || mapping.texture.size() != n || mapping.anchored.size() != n ||
      cloud.normals.size() != n || cloud.radii.size() != n)
    throw usage_error("upsample_surfels: the cloud, the parameterization and the mapping differ in size");
  UpsampleResult result;
  if (n < kCellNeighbours + 1) return result;
  const StageScope stage(interrupter, "upsample");
  const Inputs in{cloud, param, mapping, textures};
  const surfels::NeighborQuery tree{std::span<const Vec3>(cloud.positions)};
  const std::vector<Vec2> uv_per_length = texture_footprints(cloud.positions, std::vector<double>(n, 1.0), mapping);

  // 1. Cells (0-40 %): the local fits, independent per surfel.
  std::vector<Cell> cells(n);
  const std::int64_t block = 4096;
  for (std::int64_t begin = 0; begin < std::int64_t(n); begin += block) {
    check_interrupt(interrupter, 40.0 * double(begin) / double(n));
    const std::int64_t end = std::min<std::int64_t>(std::int64_t(n), begin + block);
    parallel_for(begin, end, 64, [&](std::int64_t i) {
      cells[std::size_t(i)] = make_cell(in, tree, uv_per_length, options, std::size_t(i));
    });
  }

  // 2. The budget (40-50 %): counts per cell at a common widening of the spacing.
  auto count_at = [&](double scale) {
    std::vector<std::size_t> counts(n, 0);
    parallel_for(0, std::int64_t(n), 256, [&](std::int64_t ii) {
      const auto i = std::size_t(ii);
      const Cell& c = cells[i];
      if (!c.refine || c.spacing < kMinRefinement * c.step * scale) return;
      for_each_cell_point(in, c, i, c.step * scale, [&](double, double, const Vec3&, const Vec3&) { ++counts[i]; });
    });
    std::size_t total = 0;
    for (const std::size_t c : counts) total += c;
    return total;
  };
  // About as many per cell as grid squares fit in a hexagon of the spacing's width: a count far
  // over the budget is known without visiting that many grid points (one texel of a huge image).
  double estimate = 0.0;
  for (const Cell& c : cells)
    if (c.refine) estimate += kHexagonArea * (c.spacing / c.step) * (c.spacing / c.step);
  check_interrupt(interrupter, 40.0);
  const std::size_t room = options.max_surfels > n ? options.max_surfels - n : 0;
  const bool far_over = estimate > kFarOverBudget * double(room);
  const std::size_t total = far_over ? std::size_t(std::min(estimate, 1e18)) : count_at(1.0);
  if (total > room) {
    if (options.factor)
      throw bad_input("--upsample " + number_text(*options.factor) + " would give " + (far_over ? "about " : "") +
                      std::to_string(n + total) + " surfels, above the budget of " +
                      std::to_string(options.max_surfels) + " (--max-surfels); lower the factor or raise the budget");
    result.capped = true;
    if (room == 0) {
      result.spacing_scale = std::numeric_limits<double>::infinity();
      return result;
    }
    // The smallest common widening that fits, to 1 %: doubled until it fits, then bisected.
    double fits = std::sqrt(double(total) / double(room)), too_small = 1.0;
    while (count_at(fits) > room) {
      check_interrupt(interrupter, 45.0);
      too_small = fits;
      fits *= 2.0;
    }
    while (fits > 1.01 * too_small) {
      check_interrupt(interrupter, 45.0);
      const double middle = std::sqrt(fits * too_small);
      (count_at(middle) > room ? too_small : fits) = middle;
    }
    result.spacing_scale = fits;
  }

  // 3. The inserted surfels (50-100 %), per cell, concatenated in surfel order.
  struct Added {
    Vec3 position, normal, direction;
    Vec2 uv;
    double radius;
    glm::dvec3 colour;
  };
  std::vector<std::vector<Added>> added(n);
  std::mutex error_mutex;
  std::string error;
  const bool mipmap = textures.options().filter == TextureFilter::Mipmap;
  const double scale = result.spacing_scale;
  for (std::int64_t begin = 0; begin < std::int64_t(n); begin += block) {
    check_interrupt(interrupter, 50.0 + 50.0 * double(begin) / double(n));
    const std::int64_t end = std::min<std::int64_t>(std::int64_t(n), begin + block);
    parallel_for(begin, end, 16, [&](std::int64_t ii) {
      const auto i = std::size_t(ii);
      const Cell& c = cells[i];
      const double step = c.step * scale;
      if (!c.refine || c.spacing < kMinRefinement * step) return;
      const double radius = kRadiusPerSpacing * step;
      const int id = mapping.texture[i];
      try { // never let an exception escape a parallel region
        for_each_cell_point(in, c, i, step, [&](double a, double b, const Vec3& p, const Vec3& normal) {
          Added s;
          s.normal = normal;
          s.position = p;
          s.radius = radius;
          s.direction = glm::normalize(param.directions[i] + a * c.direction_du + b * c.direction_dv);
          s.uv = mapping.anchored[i] != 0 ? mapping.uv[i] + a * c.uv_du + b * c.uv_dv
                                          : spheremap::default_uv(param.frame.angles(s.direction), param.layout);
          const Vec2 footprint = mipmap ? radius * c.uv_per_length : Vec2(0.0);
          s.colour = textures.sample(id, s.uv, footprint);
          added[i].push_back(s);
        });
      } catch (const std::exception& e) {
        const std::lock_guard lock(error_mutex);
        if (error.empty()) error = e.what();
      }
    });
    if (!error.empty()) throw bad_input(error);
  }

  surfels::InsertedSurfels& out = result.inserted;
  std::vector<double> before, after;
  for (std::size_t i = 0; i < n; ++i) {
    if (added[i].empty()) continue;
    ++result.refined;
    before.push_back(cells[i].spacing * cells[i].texels_per_length);
    after.push_back(cells[i].step * scale * cells[i].texels_per_length);
    const std::uint32_t flags = surfels::kFlagsInserted | surfels::kFlagsMapped |
                                (std::uint32_t(mapping.texture[i]) << surfels::kFlagsTextureShift);
    for (const Added& s : added[i]) {
      out.parent.push_back(i);
      out.surfels.positions.push_back(s.position);
      out.surfels.normals.push_back(s.normal);
      out.surfels.radii.push_back(s.radius);
      out.surfels.colours.push_back(s.colour);
      out.directions.push_back(s.direction);
      out.uvs.push_back(s.uv);
      out.flags.push_back(flags);
    }
  }
  result.texels_before = median(std::move(before));
  result.texels_after = median(std::move(after));
  return result;
}

} // namespace levelset::texturemap
