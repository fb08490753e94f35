// Half-edge collapses of a triangulated sphere and their undoing. See progressive_mesh.h.
#include "progressive_mesh.h"

#include "levelset/surfelgraph/surfel_graph.h"
#include "levelset/base/error.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <queue>
#include <stdexcept>
#include <string>

namespace levelset::spheremap::detail {
namespace {

using Index = std::uint32_t;

std::size_t find_in(const Ring& ring, Index x) {
  return std::size_t(std::find(ring.begin(), ring.end(), x) - ring.begin());
}

class Simplifier {
public:
  Simplifier(std::vector<Ring>& rings, const std::vector<Vec3>& positions)
      : rings_(rings), positions_(positions), live_(0) {
    for (const Ring& r : rings) live_ += !r.empty();
  }

  std::vector<Collapse> run(Interrupter* interrupter, SimplificationStats& stats) {
    std::vector<Collapse> history;
    // A candidate found illegal is dropped; it may become legal after later collapses, so the
    // queue is refilled until a pass makes none. Then the same without the 3D checks.
    for (bool strict : {true, false}) {
      for (bool progress = true; progress && live_ > 4;) {
        progress = false;
        fill_queue();
        while (!queue_.empty() && live_ > 4) {
          const Candidate c = queue_.top();
          queue_.pop();
          if (rings_[c.removed].empty() || rings_[c.kept].empty() || !legal(c.removed, c.kept, strict)) continue;
          history.push_back(collapse(c.removed, c.kept));
          stats.relaxed += !strict;
          progress = true;
          const Ring& r = history.back().ring; // the kept vertex's new edges: to a2 .. a(k-1)
          for (std::size_t i = 2; i + 1 < r.size(); ++i) push(r[i], c.kept), push(c.kept, r[i]);
          if (history.size() % 4096 == 0)
            check_interrupt(interrupter);
        }
      }
    }
    if (live_ != 4)
      throw internal_error("simplification stopped at " + std::to_string(live_) +
                               " vertices, not at a tetrahedron (the graph is no sphere)");
    stats.collapses = history.size();
    return history;
  }

private:
  struct Candidate {
    double length;
    Index removed, kept;
    bool operator<(const Candidate& o) const { return length > o.length; } // shortest on top
  };

  void push(Index removed, Index kept) {
    queue_.push({glm::length(positions_[removed] - positions_[kept]), removed, kept});
  }
  void fill_queue() {
    queue_ = {};
    for (std::size_t v = 0; v < rings_.size(); ++v)
      for (Index u : rings_[v]) push(Index(v), u);
  }

  /// The ring of v rotated to start at u (a member of it).
  [[nodiscard]] Ring ring_from(Index v, Index u) const {
    const Ring& r = rings_[v];
    const std::size_t at = find_in(r, u);
    Ring out;
    out.reserve(r.size());
    for (std::size_t k = 0; k < r.size(); ++k) out.push_back(r[(at + k) % r.size()]);
    return out;
  }

  /// v's ring is (u, a1, ..., ak). Link condition: u and v share only a1 and ak.
  [[nodiscard]] bool legal(Index v, Index u, bool strict) const {
    constexpr std::size_t kMaxDegree = 24;
    if (find_in(rings_[v], u) == rings_[v].size()) return false;
    const Ring r = ring_from(v, u);
    const std::size_t k = r.size() - 1;
    if (rings_[r[1]].size() < 4 || rings_[r[k]].size() < 4) return false; // they lose v
    const std::size_t new_degree = rings_[u].size() + k - 3;
    if (new_degree < 3 || (strict && new_degree > kMaxDegree)) return false;
    for (std::size_t i = 2; i < k; ++i)
      if (find_in(rings_[u], r[i]) != rings_[u].size()) return false;
    if (!strict) return true;
    for (std::size_t i = 1; i < k; ++i) { // (v, ai, ai+1) becomes (u, ai, ai+1)
      const Vec3& a = positions_[r[i]];
      const Vec3& b = positions_[r[i + 1]];
      const Vec3 before = glm::cross(a - positions_[v], b - positions_[v]);
      const Vec3 after = glm::cross(a - positions_[u], b - positions_[u]);
      if (!(glm::dot(before, after) > 0.0)) return false;
    }
    return true;
  }

  Collapse collapse(Index v, Index u) {
    Collapse c{v, u, ring_from(v, u)};
    const Ring& r = c.ring;
    const std::size_t k = r.size() - 1;
    Ring& ru = rings_[u]; // ..., a1, v, ak, ... -> a1, a2, ..., ak
    const std::size_t at = find_in(ru, v);
    ru.erase(ru.begin() + std::ptrdiff_t(at));
    ru.insert(ru.begin() + std::ptrdiff_t(at), r.begin() + 2, r.begin() + std::ptrdiff_t(k));
    for (Index end : {r[1], r[k]}) { // a2, v, u -> a2, u and u, v, a(k-1) -> u, a(k-1)
      Ring& re = rings_[end];
      re.erase(re.begin() + std::ptrdiff_t(find_in(re, v)));
    }
    for (std::size_t i = 2; i < k; ++i) {
      Ring& ri = rings_[r[i]];
      ri[find_in(ri, v)] = u;
    }
    rings_[v].clear();
    --live_;
    return c;
  }

  std::vector<Ring>& rings_;
  const std::vector<Vec3>& positions_;
  std::size_t live_;
  std::priority_queue<Candidate> queue_;
};

} // namespace

std::vector<Ring> triangulated_sphere(const surfelgraph::SurfelGraph& graph) {
  const std::size_t n = graph.size();
  std::vector<Ring> rings(n);
  std::size_t darts = 0;
  for (std::size_t i = 0; i < n; ++i) {
    rings[i].assign(graph.members.begin() + graph.offsets[i], graph.members.begin() + graph.offsets[i + 1]);
    darts += rings[i].size();
    if (rings[i].size() < 3)
      throw internal_error("surfel " + std::to_string(i) + " has " + std::to_string(rings[i].size()) +
                               " neighbours in the graph (on a sphere every one has 3 or more)");
  }
  for (std::size_t x = 0; x < n; ++x) {
    const Ring& r = rings[x];
    for (std::size_t k = 0; k < r.size(); ++k) { // triangle (x, a, b): b's ring has x, then a
      const Index a = r[k], b = r[(k + 1) % r.size()];
      const Ring& rb = rings[b];
      const std::size_t at = find_in(rb, Index(x));
      if (at == rb.size() || rb[(at + 1) % rb.size()] != a)
        throw internal_error("the graph's face after surfel " + std::to_string(x) + " is no triangle");
    }
  }
  if (6 * n != darts + 12) // all faces triangles: E = darts / 2, F = darts / 3
    throw internal_error("the graph is no sphere: V - E + F = " + std::to_string(long(n) - long(darts) / 6));
  return rings;
}

std::vector<Collapse> simplify_to_tetrahedron(std::vector<Ring>& rings, const std::vector<Vec3>& positions,
                                              Interrupter* interrupter, SimplificationStats& stats) {
  return Simplifier(rings, positions).run(interrupter, stats);
}

void undo_collapse(std::vector<Ring>& rings, const Collapse& c) {
  const Ring& r = c.ring;
  const std::size_t k = r.size() - 1;
  Ring& ru = rings[c.kept]; // a1, a2, ..., ak -> a1, v, ak
  for (std::size_t i = 2; i < k; ++i) ru.erase(ru.begin() + std::ptrdiff_t(find_in(ru, r[i])));
  ru.insert(ru.begin() + std::ptrdiff_t(find_in(ru, r[1]) + 1), c.removed);
  Ring& first = rings[r[1]]; // a2, u -> a2, v, u
  first.insert(first.begin() + std::ptrdiff_t(find_in(first, c.kept)), c.removed);
  Ring& last = rings[r[k]]; // u, a(k-1) -> u, v, a(k-1)
  last.insert(last.begin() + std::ptrdiff_t(find_in(last, c.kept) + 1), c.removed);
  for (std::size_t i = 2; i < k; ++i) {
    Ring& ri = rings[r[i]];
    ri[find_in(ri, c.kept)] = c.removed;
  }
  rings[c.removed] = r;
}

} // namespace levelset::spheremap::detail
