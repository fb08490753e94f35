#include "splatlod.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <unordered_set>

namespace surfeltex {

namespace {

/// Grid cell of a point, packed into one key (21 bits a coordinate).
std::uint64_t cellKey(const QVector3D& p, const QVector3D& origin, float spacing) {
  auto index = [&](float x, float o) {
    return std::uint64_t(std::clamp(std::floor((x - o) / spacing), 0.0f, 2097151.0f));
  };
  return index(p.x(), origin.x()) | index(p.y(), origin.y()) << 21 |
         index(p.z(), origin.z()) << 42;
}

std::size_t occupiedCells(const SurfelData& data, const QVector3D& origin, float spacing) {
  std::unordered_set<std::uint64_t> cells;
  cells.reserve(data.size() / 4);
  for (std::size_t i = 0; i < data.size(); ++i) cells.insert(cellKey(data.position(i), origin, spacing));
  return cells.size();
}

} // namespace

SplatLevels buildSplatLevels(const SurfelData& data, int coarsest) {
  SplatLevels levels;
  const int n = static_cast<int>(data.size());
  levels.order.resize(data.size());
  std::iota(levels.order.begin(), levels.order.end(), 0u);
  if (n < 2 * coarsest || coarsest < 1) {
    levels.ends = {n};
    levels.cell = {0.0f};
    return levels;
  }
  // Random order within each level, so a level is not biased towards the file order.
  std::vector<std::uint32_t> shuffled = levels.order;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(12345u));

  QVector3D lo = data.position(0), hi = lo;
  double discArea = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const QVector3D p = data.position(i);
    lo = QVector3D(std::min(lo.x(), p.x()), std::min(lo.y(), p.y()), std::min(lo.z(), p.z()));
    hi = QVector3D(std::max(hi.x(), p.x()), std::max(hi.y(), p.y()), std::max(hi.z(), p.z()));
    discArea += 3.14159265 * data.cloud.radii[i] * data.cloud.radii[i];
  }
  const float extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z(), 1e-12f});
  // The spacing whose grid has about `coarsest` occupied cells: on a surface the count
  // goes as 1 / spacing^2, so a few corrections from a guess converge.
  float spacing = discArea > 0.0 ? float(std::sqrt(discArea / (2.0 * coarsest)))
                                 : extent / std::sqrt(float(coarsest));
  spacing = std::clamp(spacing, extent / 2e6f, extent);
  for (int iteration = 0; iteration < 4; ++iteration) {
    const double count = double(occupiedCells(data, lo, spacing));
    spacing *= float(std::sqrt(count / double(coarsest)));
    spacing = std::clamp(spacing, extent / 2e6f, extent);
  }

  std::vector<char> taken(data.size(), 0);
  std::vector<std::uint32_t> order;
  order.reserve(data.size());
  for (double target = coarsest; target <= 0.5 * n; target *= 2.0, spacing /= std::sqrt(2.0f)) {
    std::unordered_set<std::uint64_t> cells;
    cells.reserve(std::size_t(2 * target));
    for (std::uint32_t i : order) cells.insert(cellKey(data.position(i), lo, spacing));
    for (std::uint32_t i : shuffled)
      if (!taken[i] && cells.insert(cellKey(data.position(i), lo, spacing)).second) {
        taken[i] = 1;
        order.push_back(i);
      }
    levels.ends.push_back(static_cast<int>(order.size()));
    levels.cell.push_back(spacing);
  }
  for (std::uint32_t i : shuffled)
    if (!taken[i]) order.push_back(i);
  levels.ends.push_back(n);
  levels.cell.push_back(0.0f);
  levels.order = std::move(order);
  return levels;
}

int FrameBudget::chooseLevel(const SplatLevels& levels) const {
  const int last = static_cast<int>(levels.ends.size()) - 1;
  if (m_secondsPerSplat <= 0.0) return 0; // nothing known yet: start coarse
  const double splatBudget = std::max(m_budget - m_overhead, 0.25 * m_budget);
  int best = 0;
  for (int l = 0; l <= last; ++l)
    if (double(levels.ends[std::size_t(l)]) * m_secondsPerSplat <= splatBudget) best = l;
  return best;
}

void FrameBudget::recordOverhead(double seconds) {
  if (seconds < 0.0) return;
  m_overhead = seconds > m_overhead ? seconds : 0.7 * m_overhead + 0.3 * seconds;
}

void FrameBudget::record(int splats, double seconds) {
  if (splats <= 0 || seconds <= 0.0) return;
  const double cost = seconds / double(splats);
  // Smoothed, but quick to react when frames get slower (a bigger window, a busy machine).
  m_secondsPerSplat = m_secondsPerSplat <= 0.0 || cost > m_secondsPerSplat
                          ? cost
                          : 0.7 * m_secondsPerSplat + 0.3 * cost;
}

} // namespace surfeltex
