#include "picking.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace surfeltex {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kBlockSize = 64;

/// Distance along the ray to surfel i's disc, or infinity when the ray misses it.
float discHit(const SurfelData& data, std::size_t i, const Ray& ray) {
  const QVector3D c = data.position(i);
  const QVector3D normal = data.normal(i);
  const float r = data.radius(i);
  const float denom = QVector3D::dotProduct(ray.direction, normal);
  // Edge-on: hit if the ray passes within the radius of the centre.
  const float t = std::fabs(denom) > 1e-6f ? QVector3D::dotProduct(c - ray.origin, normal) / denom
                                           : QVector3D::dotProduct(c - ray.origin, ray.direction);
  if ((ray.origin + t * ray.direction - c).lengthSquared() > r * r) return kInf;
  return t > 0.0f ? t : kInf;
}

struct Candidate {
  std::uint32_t index;
  float t;
};

/// The selection rule of pickSurfelHit over the discs the ray crosses.
PickHit choose(const SurfelData& data, const std::vector<Candidate>& hits, const Ray& ray) {
  float nearest = kInf;
  for (const Candidate& h : hits) nearest = std::min(nearest, h.t);
  PickHit result;
  if (nearest == kInf) return result;
  result.distance = nearest;
  float bestDistance = kInf;
  for (const Candidate& h : hits) {
    if (h.t > nearest + 2.0f * data.radius(h.index)) continue;
    const QVector3D c = data.position(h.index);
    const float along = QVector3D::dotProduct(c - ray.origin, ray.direction);
    const float distance = (ray.origin + along * ray.direction - c).lengthSquared();
    if (distance < bestDistance || (distance == bestDistance && int(h.index) < result.surfel)) {
      bestDistance = distance;
      result.surfel = int(h.index);
    }
  }
  return result;
}

/// Interleaves the low 10 bits of x, y, z (Morton order).
std::uint32_t morton(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  auto spread = [](std::uint32_t v) {
    v &= 0x3ff;
    v = (v | (v << 16)) & 0x030000ff;
    v = (v | (v << 8)) & 0x0300f00f;
    v = (v | (v << 4)) & 0x030c30c3;
    v = (v | (v << 2)) & 0x09249249;
    return v;
  };
  return spread(x) | spread(y) << 1 | spread(z) << 2;
}

} // namespace

PickHit pickSurfelHit(const SurfelData& data, const Ray& ray) {
  std::vector<Candidate> hits;
  for (std::size_t i = 0; i < data.size(); ++i)
    if (const float t = discHit(data, i, ray); t < kInf) hits.push_back({std::uint32_t(i), t});
  return choose(data, hits, ray);
}

int pickSurfel(const SurfelData& data, const Ray& ray) { return pickSurfelHit(data, ray).surfel; }

void SurfelPicker::clear() {
  m_data = nullptr;
  m_order.clear();
  m_blocks.clear();
}

void SurfelPicker::build(const SurfelData& data) {
  clear();
  m_data = &data;
  const std::size_t n = data.size();
  if (n == 0) return;
  QVector3D lo = data.position(0), hi = lo;
  for (std::size_t i = 0; i < n; ++i) {
    const QVector3D p = data.position(i);
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  }
  const QVector3D extent = hi - lo;
  std::vector<std::uint32_t> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t cell[3];
    for (int k = 0; k < 3; ++k)
      cell[k] = extent[k] > 0.0f
                    ? std::uint32_t(std::clamp((data.position(i)[k] - lo[k]) / extent[k] * 1023.0f, 0.0f, 1023.0f))
                    : 0u;
    keys[i] = morton(cell[0], cell[1], cell[2]);
  }
  m_order.resize(n);
  std::iota(m_order.begin(), m_order.end(), 0u);
  std::stable_sort(m_order.begin(), m_order.end(),
                   [&keys](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  for (std::size_t begin = 0; begin < n; begin += kBlockSize) {
    const std::size_t end = std::min(n, begin + kBlockSize);
    QVector3D bLo = data.position(m_order[begin]), bHi = bLo;
    for (std::size_t k = begin; k < end; ++k)
      for (int a = 0; a < 3; ++a) {
        bLo[a] = std::min(bLo[a], data.position(m_order[k])[a]);
        bHi[a] = std::max(bHi[a], data.position(m_order[k])[a]);
      }
    const QVector3D centre = 0.5f * (bLo + bHi);
    float radius = 0.0f;
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = m_order[k];
      radius = std::max(radius, (data.position(i) - centre).length() + data.radius(i));
    }
    // A little slack for the rounding of the per-disc tests.
    m_blocks.push_back({centre, radius * 1.0001f + 1e-7f, int(begin), int(end)});
  }
}

PickHit SurfelPicker::pick(const Ray& ray) const {
  std::vector<Candidate> hits;
  if (m_data == nullptr) return {};
  for (const Block& block : m_blocks) {
    const QVector3D toCentre = block.centre - ray.origin;
    const float along = QVector3D::dotProduct(toCentre, ray.direction);
    if (along < -block.radius) continue; // behind the origin
    if ((toCentre - along * ray.direction).lengthSquared() > block.radius * block.radius) continue;
    for (int k = block.begin; k < block.end; ++k) {
      const std::uint32_t i = m_order[std::size_t(k)];
      if (const float t = discHit(*m_data, i, ray); t < kInf) hits.push_back({i, t});
    }
  }
  return choose(*m_data, hits, ray);
}

} // namespace surfeltex
