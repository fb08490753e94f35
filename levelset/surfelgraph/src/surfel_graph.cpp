// Planar neighbour graph of the surfels from their fans. See surfel_graph.h.
#include "levelset/surfelgraph/surfel_graph.h"

#include "levelset/base/parallel.h"

#include "edge_flips.h"

#include "surface_predicates.h"

#include <Eigen/Dense>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace levelset::surfelgraph {
namespace {

using detail::adjacent;
using detail::cotangent_facing;
using detail::drop_member;
using detail::EdgeLengths;
using detail::facing_apart;
using detail::fit_edges_to_normals;
using detail::intrinsic_delaunay_flips;
using detail::Rings;
using detail::slot;


/// Orientation of (a, b, c) in a plane: > 0 counter-clockwise.
double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/// Step 1: greedy non-crossing selection of the fan edges, shortest first.
Rings non_crossing_edges(const SurfaceFans& fans, const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                         Interrupter* interrupter, SurfelGraphStats& stats) {
  const std::size_t n = fans.size();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> candidates;
  candidates.reserve(fans.members.size());
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = fans.offsets[i]; k < fans.offsets[i + 1]; ++k) {
      const auto a = std::uint32_t(i), b = fans.members[k];
      if (a != b) candidates.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  auto length2 = [&](const std::pair<std::uint32_t, std::uint32_t>& e) {
    const Vec3 d = positions[e.first] - positions[e.second];
    return glm::dot(d, d);
  };
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](const auto& x, const auto& y) { return length2(x) < length2(y); });
  stats.candidate_edges = candidates.size();

  Rings kept(n);
  std::vector<std::uint32_t> near;
  std::size_t tested = 0;
  for (const auto& [a, b] : candidates) {
    if ((++tested & 0xffff) == 0) check_interrupt(interrupter, 20.0 * double(tested) / double(candidates.size()));
    Vec3 normal = normals[a] + normals[b];
    if (!(glm::length(normal) > 1e-12)) normal = normals[a];
    normal = glm::normalize(normal);
    const Vec3 e1 = orthogonal(normal), e2 = glm::cross(normal, e1);
    const Vec3 origin = 0.5 * (positions[a] + positions[b]);
    auto plane = [&](std::uint32_t v) {
      const Vec3 d = positions[v] - origin;
      return Vec2(glm::dot(d, e1), glm::dot(d, e2));
    };
    const Vec2 pa = plane(a), pb = plane(b);
    near.clear();
    for (const std::uint32_t end : {a, b}) {
      for (std::uint32_t k = fans.offsets[end]; k < fans.offsets[end + 1]; ++k) near.push_back(fans.members[k]);
      near.insert(near.end(), kept[end].begin(), kept[end].end());
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    bool crosses = false;
    for (std::size_t u = 0; u < near.size() && !crosses; ++u) {
      // Edges of the other side of a thin part overlap in the plane without crossing.
      const std::uint32_t c = near[u];
      if (c == a || c == b || !(glm::dot(normals[c], normal) > 0.0)) continue;
      const Vec2 pc = plane(c);
      for (const std::uint32_t d : kept[c]) {
        if (d == a || d == b || !(glm::dot(normals[d], normal) > 0.0)) continue;
        const Vec2 pd = plane(d);
        // Proper crossing: each segment's endpoints strictly on opposite sides of the other.
        if (orient(pa, pb, pc) * orient(pa, pb, pd) < 0.0 && orient(pc, pd, pa) * orient(pc, pd, pb) < 0.0) {
          crosses = true;
          break;
        }
      }
    }
    if (crosses) {
      ++stats.crossing_edges;
      continue;
    }
    kept[a].push_back(b);
    kept[b].push_back(a);
  }
  return kept;
}

/// One ring sorted counter-clockwise about `normal`.
void sort_ring(std::vector<std::uint32_t>& ring, std::uint32_t i, const Vec3& normal, const std::vector<Vec3>& positions) {
  const Vec3 n = glm::normalize(normal);
  const Vec3 e1 = orthogonal(n), e2 = glm::cross(n, e1);
  std::vector<std::pair<double, std::uint32_t>> by_angle;
  for (const std::uint32_t j : ring) {
    const Vec3 d = positions[j] - positions[i];
    by_angle.emplace_back(std::atan2(glm::dot(d, e2), glm::dot(d, e1)), j);
  }
  std::sort(by_angle.begin(), by_angle.end());
  for (std::size_t k = 0; k < by_angle.size(); ++k) ring[k] = by_angle[k].second;
}

/// Step 2: each ring sorted counter-clockwise about the surfel's normal.
void sort_rings(Rings& rings, const std::vector<Vec3>& positions, const std::vector<Vec3>& normals) {
  for (std::size_t i = 0; i < rings.size(); ++i) sort_ring(rings[i], std::uint32_t(i), normals[i], positions);
}

/// Face label of every directed edge (i -> rings[i][k]), flattened ring by ring; returns the
/// face count. A face is traced from (i -> j) on to (j -> the member before i in j's ring).
std::size_t label_faces(const Rings& rings, std::vector<std::size_t>& first, std::vector<std::uint32_t>& face) {
  const std::size_t n = rings.size();
  first.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) first[i + 1] = first[i] + rings[i].size();
  constexpr auto kNone = std::uint32_t(-1);
  face.assign(first[n], kNone);
  std::uint32_t faces = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < rings[i].size(); ++k) {
      if (face[first[i] + k] != kNone) continue;
      auto from = std::uint32_t(i);
      std::size_t at = k;
      while (face[first[from] + at] == kNone) {
        face[first[from] + at] = faces;
        const std::uint32_t to = rings[from][at];
        const std::size_t back = slot(rings, to, from);
        const std::size_t m = rings[to].size();
        at = (back + m - 1) % m;
        from = to;
      }
      ++faces;
    }
  return faces;
}

/// True if b is reached from a without the edge (a, b) within `limit` surfels of a
/// breadth-first search: the edge is then no bridge, and no part of a cut either once the
/// other edges removed in the same pass are gone (each removal checks the rings as they are).
bool connected_without(const Rings& rings, std::uint32_t a, std::uint32_t b, std::vector<std::uint32_t>& seen,
                       std::size_t limit) {
  seen.clear();
  seen.push_back(a);
  for (std::size_t h = 0; h < seen.size() && seen.size() < limit; ++h)
    for (const std::uint32_t j : rings[seen[h]]) {
      if (seen[h] == a && j == b) continue;
      if (j == b) return true;
      if (std::find(seen.begin(), seen.end(), j) == seen.end()) seen.push_back(j);
    }
  return false;
}

/// Step 3: removes edges that lie on one face on both sides (see the header).
void untwist(Rings& rings, const std::vector<Vec3>& positions, Interrupter* interrupter, SurfelGraphStats& stats) {
  std::vector<std::size_t> first;
  std::vector<std::uint32_t> face, seen;
  constexpr int kMaxPasses = 1000;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    check_interrupt(interrupter, 20.0 + 0.01 * pass);
    const std::size_t faces = label_faces(rings, first, face);
    // The longest twisted edge of each face; a surfel keeps at least three neighbours, so the
    // graph stays connected (a bridge also lies twice on its face).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> longest(faces, {0, 0});
    std::vector<double> longest_length(faces, -1.0);
    bool any = false;
    for (std::size_t i = 0; i < rings.size(); ++i)
      for (std::size_t k = 0; k < rings[i].size(); ++k) {
        const std::uint32_t j = rings[i][k];
        if (j < i || rings[i].size() <= 3 || rings[j].size() <= 3) continue;
        const std::uint32_t f = face[first[i] + k];
        if (face[first[j] + slot(rings, j, std::uint32_t(i))] != f) continue;
        const double len = glm::length(positions[i] - positions[j]);
        if (len > longest_length[f]) longest_length[f] = len, longest[f] = {std::uint32_t(i), j}, any = true;
      }
    if (!any) return;
    const std::size_t removed_before = stats.twisted_edges;
    for (std::size_t f = 0; f < faces; ++f) {
      if (longest_length[f] < 0.0) continue;
      const auto [a, b] = longest[f];
      if (rings[a].size() > 3 && rings[b].size() > 3 && connected_without(rings, a, b, seen, 256) &&
          drop_member(rings, a, b)) {
        drop_member(rings, b, a);
        ++stats.twisted_edges;
      }
    }
    if (stats.twisted_edges == removed_before) return;
  }
}

/// Faces through v: the face cycles of v's outgoing darts (every face that passes v leaves it
/// by one), each counted once. Only these change when v's ring is reordered.
std::size_t faces_through(const Rings& rings, std::uint32_t v, std::vector<std::pair<std::uint32_t, std::size_t>>& seen) {
  seen.clear();
  std::size_t faces = 0;
  for (std::size_t k = 0; k < rings[v].size(); ++k) {
    if (std::find(seen.begin(), seen.end(), std::pair<std::uint32_t, std::size_t>{v, k}) != seen.end()) continue;
    ++faces;
    std::uint32_t from = v;
    std::size_t at = k;
    do {
      seen.emplace_back(from, at);
      const std::uint32_t to = rings[from][at];
      const std::size_t m = rings[to].size();
      at = (slot(rings, to, from) + m - 1) % m;
      from = to;
    } while (!(from == v && at == k));
  }
  return faces;
}

/// Step 4: rings whose angular order is wrong (the neighbourhood is not a graph over the
/// surfel's tangent plane: lips, ear rims) pinch a face, which then passes the surfel twice.
/// For each such surfel, reorderings are tried (sorted about the normal of the best-fitting
/// plane of the ring, then each swap of two neighbours in the ring) and the one with the
/// most faces through the surfel is kept if it has more than now: Euler's V - E + F rises
/// by 2 per handle removed.
void reorder_pinched_rings(Rings& rings, const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                           Interrupter* interrupter, SurfelGraphStats& stats) {
  std::vector<std::size_t> first;
  std::vector<std::uint32_t> face;
  std::vector<std::pair<std::uint32_t, std::size_t>> seen;
  constexpr int kMaxPasses = 20;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    check_interrupt(interrupter, 30.0 + pass);
    const std::size_t faces = label_faces(rings, first, face);
    // Surfels that some face passes twice.
    std::vector<std::uint32_t> pinched;
    std::vector<std::uint32_t> count(faces, 0);
    for (std::size_t i = 0; i < rings.size(); ++i) {
      bool twice = false;
      for (std::size_t k = 0; k < rings[i].size() && !twice; ++k) twice = ++count[face[first[i] + k]] > 1;
      for (std::size_t k = 0; k < rings[i].size(); ++k) count[face[first[i] + k]] = 0;
      if (twice) pinched.push_back(std::uint32_t(i));
    }
    std::size_t reordered = 0;
    for (const std::uint32_t v : pinched) {
      std::vector<std::uint32_t>& ring = rings[v];
      const std::size_t m = ring.size();
      if (m < 3) continue;
      const std::vector<std::uint32_t> original = ring;
      std::size_t best_faces = faces_through(rings, v, seen);
      std::vector<std::uint32_t> best = original;
      auto consider = [&]() {
        const std::size_t f = faces_through(rings, v, seen);
        if (f > best_faces) best_faces = f, best = ring;
      };
      // The plane fitted to the ring (least squares through v): its normal, facing like v's.
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const std::uint32_t j : original) {
        const Vec3 d = positions[j] - positions[v];
        const Eigen::Vector3d e(d.x, d.y, d.z);
        cov += e * e.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      const Eigen::Vector3d smallest = eig.eigenvectors().col(0);
      Vec3 fitted(smallest.x(), smallest.y(), smallest.z());
      if (glm::dot(fitted, normals[v]) < 0.0) fitted = -fitted;
      sort_ring(ring, v, fitted, positions);
      consider();
      for (std::size_t k = 0; k < m; ++k) {
        ring = original;
        std::swap(ring[k], ring[(k + 1) % m]);
        consider();
      }
      ring = best;
      if (best != original) ++reordered;
    }
    stats.reordered_rings += reordered;
    if (reordered == 0) return;
  }
}

/// Step 5 (see the header): cuts the handles the local steps leave, shortest first.
class HandleCutter {
public:
  HandleCutter(Rings& rings, Interrupter* interrupter) : rings_(rings), interrupter_(interrupter) {}

  /// Cuts until the rotation system is a sphere's, no cycle is found or kMaxCuts are made
  /// (each round searches from every face); returns the cuts.
  std::size_t run(std::size_t& removed_edges, std::vector<std::uint32_t>& cut_lengths) {
    std::size_t cuts = 0;
    while (cuts < kMaxCuts) {
      check_interrupt(interrupter_, 40.0 + std::min(9.0, 0.1 * double(cuts)));
      index();
      const std::int64_t euler = std::int64_t(rings_.size()) - std::int64_t(edges_.size()) + std::int64_t(faces_);
      if (euler >= 2 || !homology_basis()) return cuts;
      const std::vector<std::uint32_t> cycle = shortest_nonseparating_cycle();
      if (cycle.empty()) return cuts;
      const Rings before = rings_;
      for (const std::uint32_t e : cycle) {
        drop_member(rings_, edges_[e].a, edges_[e].b);
        drop_member(rings_, edges_[e].b, edges_[e].a);
      }
      std::vector<std::size_t> first;
      std::vector<std::uint32_t> face;
      const std::size_t faces_after = label_faces(rings_, first, face);
      const std::int64_t euler_after =
          std::int64_t(rings_.size()) - std::int64_t(edges_.size() - cycle.size()) + std::int64_t(faces_after);
      if (euler_after != euler + 2 || !connected()) { // a separating walk after all: keep the graph
        rings_ = before;
        return cuts;
      }
      removed_edges += cycle.size();
      cut_lengths.push_back(std::uint32_t(cycle.size()));
      ++cuts;
    }
    return cuts;
  }

private:
  struct Edge {
    std::uint32_t a, b;    // a < b
    std::uint32_t fa, fb;  // faces of the darts a -> b and b -> a
  };
  static constexpr std::size_t kMaxWords = 4; // up to 256 generators per round (sound: see homology_basis)
  static constexpr int kMaxDepth = 48;        // breadth-first radius in faces
  static constexpr std::size_t kMaxCuts = 256;

  Rings& rings_;
  Interrupter* interrupter_;
  std::vector<Edge> edges_;
  std::size_t faces_ = 0;
  std::vector<std::vector<std::uint32_t>> face_edges_; // edges around each face (dual adjacency)
  std::size_t words_ = 0;
  std::vector<std::uint64_t> mask_; // per edge: the generator cycles it lies on, words_ words each

  void index() {
    std::vector<std::size_t> first;
    std::vector<std::uint32_t> face;
    faces_ = label_faces(rings_, first, face);
    edges_.clear();
    for (std::size_t i = 0; i < rings_.size(); ++i)
      for (std::size_t k = 0; k < rings_[i].size(); ++k) {
        const std::uint32_t j = rings_[i][k];
        if (j < i) continue;
        edges_.push_back({std::uint32_t(i), j, face[first[i] + k], face[first[j] + slot(rings_, j, std::uint32_t(i))]});
      }
    face_edges_.assign(faces_, {});
    for (std::uint32_t e = 0; e < edges_.size(); ++e) {
      face_edges_[edges_[e].fa].push_back(e);
      if (edges_[e].fb != edges_[e].fa) face_edges_[edges_[e].fb].push_back(e);
    }
  }

  bool connected() const {
    std::vector<std::uint8_t> seen(rings_.size(), 0);
    std::vector<std::uint32_t> queue{0};
    seen[0] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (const std::uint32_t j : rings_[queue[q]])
        if (!seen[j]) seen[j] = 1, queue.push_back(j);
    return queue.size() == rings_.size();
  }

  /// Tree-cotree (Eppstein 2003): a spanning tree C of the faces, a spanning tree T of the
  /// surfels over the edges C does not cross, and the 2g edges left over; leftover edge l
  /// closes the cycle (l + the T path between its ends), and together these span Z2
  /// homology. A cycle of faces crossing the edges S separates the surface iff it crosses
  /// every generator an even number of times: mask_[e] marks the generators through e, and
  /// S is non-separating iff the masks over S do not cancel. Fewer words than generators
  /// miss some cycles but never call a separating one non-separating.
  bool homology_basis() {
    const std::size_t n = rings_.size();
    std::vector<std::uint8_t> in_cotree(edges_.size(), 0), in_tree(edges_.size(), 0);
    std::vector<std::uint8_t> face_seen(faces_, 0);
    std::vector<std::uint32_t> queue{0};
    face_seen[0] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (const std::uint32_t e : face_edges_[queue[q]]) {
        const std::uint32_t other = edges_[e].fa == queue[q] ? edges_[e].fb : edges_[e].fa;
        if (!face_seen[other]) face_seen[other] = 1, in_cotree[e] = 1, queue.push_back(other);
      }
    // T by breadth-first search over the other edges, with parent edges and visiting order.
    std::vector<std::vector<std::uint32_t>> incident(n);
    for (std::uint32_t e = 0; e < edges_.size(); ++e)
      if (!in_cotree[e]) incident[edges_[e].a].push_back(e), incident[edges_[e].b].push_back(e);
    constexpr auto kNone = std::uint32_t(-1);
    std::vector<std::uint32_t> parent_edge(n, kNone), order{0};
    std::vector<std::uint8_t> seen(n, 0);
    seen[0] = 1;
    for (std::size_t q = 0; q < order.size(); ++q)
      for (const std::uint32_t e : incident[order[q]]) {
        const std::uint32_t other = edges_[e].a == order[q] ? edges_[e].b : edges_[e].a;
        if (!seen[other]) seen[other] = 1, in_tree[e] = 1, parent_edge[other] = e, order.push_back(other);
      }
    if (order.size() != n) return false;
    std::vector<std::uint32_t> leftover;
    for (std::uint32_t e = 0; e < edges_.size(); ++e)
      if (!in_cotree[e] && !in_tree[e]) leftover.push_back(e);
    if (leftover.empty()) return false;
    words_ = std::min(kMaxWords, (leftover.size() + 63) / 64);
    const std::size_t generators = std::min(leftover.size(), 64 * words_);
    mask_.assign(edges_.size() * words_, 0);
    // A tree edge (v, parent) lies on generator l iff exactly one end of l is below v.
    std::vector<std::uint64_t> below(n * words_, 0);
    for (std::size_t g = 0; g < generators; ++g) {
      const std::uint32_t e = leftover[g];
      const std::uint64_t bit = std::uint64_t(1) << (g % 64);
      mask_[e * words_ + g / 64] ^= bit;
      below[edges_[e].a * words_ + g / 64] ^= bit;
      below[edges_[e].b * words_ + g / 64] ^= bit;
    }
    for (std::size_t q = order.size(); q-- > 1;) {
      const std::uint32_t v = order[q], e = parent_edge[v];
      const std::uint32_t up = edges_[e].a == v ? edges_[e].b : edges_[e].a;
      for (std::size_t w = 0; w < words_; ++w) {
        mask_[e * words_ + w] = below[v * words_ + w];
        below[up * words_ + w] ^= below[v * words_ + w];
      }
    }
    return true;
  }

  /// What one breadth-first search over the faces keeps: its distances and tree.
  struct SearchScratch {
    std::vector<std::uint32_t> depth, parent, touched;
    std::vector<std::uint64_t> face_mask;
  };
  /// The first crossing a search from a root finds: the cycle's length in edges crossed (0: none
  /// before the limit) and the depth of the face whose edge closed it.
  struct Crossing {
    std::size_t length = 0;
    std::uint32_t depth = 0;
  };
  static constexpr auto kNoFace = std::uint32_t(-1);
  /// Roots searched between two updates of the length limit; fixed, so the limit each root
  /// sees, and with it the cycle chosen, does not depend on the thread count.
  static constexpr std::uint32_t kRootsPerRound = 512;

  SearchScratch scratch() const {
    return {std::vector<std::uint32_t>(faces_, kNoFace), std::vector<std::uint32_t>(faces_, kNoFace), {},
            std::vector<std::uint64_t>(faces_ * words_, 0)};
  }

  /// Breadth-first search over the faces from `root`, popping faces while 2 × depth + 1 <
  /// `limit`; the first pair of branches that meet across an edge with masks that do not
  /// cancel closes a non-separating cycle (`closing`: that edge).
  Crossing search(std::uint32_t root, std::size_t limit, SearchScratch& s, std::uint32_t* closing) const {
    for (const std::uint32_t f : s.touched) s.depth[f] = kNoFace;
    s.touched.assign(1, root);
    s.depth[root] = 0, s.parent[root] = kNoFace;
    std::fill_n(s.face_mask.begin() + std::ptrdiff_t(root * words_), words_, 0);
    for (std::size_t q = 0; q < s.touched.size(); ++q) {
      const std::uint32_t u = s.touched[q];
      if (2 * s.depth[u] + 1 >= limit) break;
      for (const std::uint32_t e : face_edges_[u]) {
        if (e == s.parent[u]) continue;
        const std::uint32_t v = edges_[e].fa == u ? edges_[e].fb : edges_[e].fa;
        if (s.depth[v] == kNoFace) {
          s.depth[v] = s.depth[u] + 1, s.parent[v] = e;
          for (std::size_t w = 0; w < words_; ++w)
            s.face_mask[v * words_ + w] = s.face_mask[u * words_ + w] ^ mask_[e * words_ + w];
          s.touched.push_back(v);
          continue;
        }
        bool crosses = false;
        for (std::size_t w = 0; w < words_ && !crosses; ++w)
          crosses = (s.face_mask[u * words_ + w] ^ s.face_mask[v * words_ + w] ^ mask_[e * words_ + w]) != 0;
        if (crosses) {
          if (closing != nullptr) *closing = e;
          return {s.depth[u] + s.depth[v] + 1, s.depth[u]};
        }
      }
    }
    return {};
  }

  /// A search from every face beside an edge on a generator (every non-separating cycle
  /// crosses one: its masks do not cancel); the shortest cycle found (in edges crossed), from
  /// the first root that finds it, is returned as its edges. Each root's search is bounded
  /// by the shortest cycle found before it. The roots are searched in parallel rounds under the
  /// limit at the round's start, and the round's results are then taken in root order: a
  /// search under a larger limit runs the same way until it stops, so each root's result
  /// under the serial limit follows from its crossing's depth, and the cycle chosen is the
  /// serial search's.
  std::vector<std::uint32_t> shortest_nonseparating_cycle() {
    const int workers = std::max(1, thread_count());
    std::vector<SearchScratch> scratches;
    for (int w = 0; w < workers; ++w) scratches.push_back(scratch());
    std::size_t best_length = 2 * kMaxDepth + 2;
    std::uint32_t best_root = kNoFace;
    std::vector<std::uint8_t> is_root(faces_, 0);
    for (std::uint32_t e = 0; e < edges_.size(); ++e)
      for (std::size_t w = 0; w < words_; ++w)
        if (mask_[e * words_ + w] != 0) is_root[edges_[e].fa] = is_root[edges_[e].fb] = 1;
    std::vector<std::uint32_t> roots;
    for (std::uint32_t f = 0; f < faces_; ++f)
      if (is_root[f]) roots.push_back(f);
    std::vector<Crossing> found(kRootsPerRound);
    for (std::size_t begin = 0; begin < roots.size(); begin += kRootsPerRound) {
      check_interrupt(interrupter_, 40.0);
      const std::size_t end = std::min(roots.size(), begin + kRootsPerRound);
      const std::size_t limit = best_length;
      parallel_for(0, workers, 1, [&](std::int64_t w) {
        for (std::size_t k = begin + std::size_t(w); k < end; k += std::size_t(workers))
          found[k - begin] = search(roots[k], limit, scratches[std::size_t(w)], nullptr);
      });
      for (std::size_t k = begin; k < end; ++k) {
        const Crossing c = found[k - begin];
        if (c.length != 0 && 2 * std::size_t(c.depth) + 1 < best_length && c.length < best_length)
          best_length = c.length, best_root = roots[k];
      }
    }
    if (best_root == kNoFace) return {};
    SearchScratch& s = scratches.front();
    std::uint32_t closing = kNoFace;
    search(best_root, 2 * kMaxDepth + 2, s, &closing); // deterministic: the same first crossing
    // The edges crossed: the closing one and both tree paths back to their common face.
    std::vector<std::uint32_t> cycle{closing};
    std::uint32_t u = edges_[closing].fa, v = edges_[closing].fb;
    while (u != v) {
      std::uint32_t& deeper = s.depth[u] >= s.depth[v] ? u : v;
      const std::uint32_t e = s.parent[deeper];
      cycle.push_back(e);
      deeper = edges_[e].fa == deeper ? edges_[e].fb : edges_[e].fa;
    }
    std::sort(cycle.begin(), cycle.end());
    cycle.erase(std::unique(cycle.begin(), cycle.end()), cycle.end());
    return cycle;
  }
};

/// Every face of more than three sides, most sides first.
std::vector<FacePolygon> face_polygons(const Rings& rings, const std::vector<Vec3>& positions) {
  std::vector<std::size_t> first;
  std::vector<std::uint32_t> face;
  const std::size_t faces = label_faces(rings, first, face);
  std::vector<std::uint32_t> sides(faces, 0);
  std::vector<double> perimeter(faces, 0.0);
  std::vector<Vec3> area(faces, Vec3(0.0)); // twice the vector area: sum of p_from x p_to
  std::vector<std::vector<std::uint32_t>> rim(faces);
  for (std::size_t i = 0; i < rings.size(); ++i)
    for (std::size_t k = 0; k < rings[i].size(); ++k) {
      const std::uint32_t f = face[first[i] + k];
      const Vec3 &a = positions[i], &b = positions[rings[i][k]];
      ++sides[f];
      rim[f].push_back(std::uint32_t(i));
      perimeter[f] += glm::length(b - a);
      area[f] += glm::cross(a, b);
    }
  std::vector<FacePolygon> out;
  for (std::size_t f = 0; f < faces; ++f)
    if (sides[f] > 3)
      out.push_back({sides[f],
                     perimeter[f] > 0.0 ? 2.0 * std::numbers::pi * glm::length(area[f]) / (perimeter[f] * perimeter[f])
                                        : 0.0,
                     glm::length(area[f]) > 0.0 ? glm::normalize(area[f]) : Vec3(0.0),
                     std::move(rim[f])});
  std::stable_sort(out.begin(), out.end(), [](const FacePolygon& x, const FacePolygon& y) { return x.sides > y.sides; });
  return out;
}

/// True if the ear (a, b, c) of a face faces against its surfels' normals or its chord joins
/// the two sides of a thin part (a thin ear, whose shortest chords join front and back
/// surfels).
bool folded_ear(const std::vector<Vec3>& positions, const std::vector<Vec3>& normals, std::uint32_t a, std::uint32_t b,
                std::uint32_t c) {
  const Vec3 cross = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
  return !(glm::dot(cross, normals[a] + normals[b] + normals[c]) > 0.0) || facing_apart(normals[a], normals[c]);
}

/// Step 6: every face of more than three sides is triangulated by ear clipping, the shortest
/// chord first (folded ears last), never a chord that is an edge already. A planar graph whose faces are all
/// triangles (and has no double edges) is 3-connected, which Tutte's theorem needs: the cuts
/// and the dropped edges leave surfels of degree 1 or 2 and pairs of surfels that separate a
/// limb, where the embedding degenerates onto a segment and
/// the orientation of its triangles is rounding. A chord inside a face keeps the rotation
/// system planar: at each end it enters the ring in the gap the face occupies there.
std::size_t triangulate_faces(Rings& rings, const std::vector<Vec3>& positions, const std::vector<Vec3>& normals,
                              Interrupter* interrupter) {
  std::vector<std::size_t> first;
  std::vector<std::uint32_t> face;
  const std::size_t faces = label_faces(rings, first, face);
  // The faces' walks, from the labels: one dart per face starts its walk.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> start(faces, {std::uint32_t(-1), 0});
  std::vector<std::uint32_t> length(faces, 0);
  for (std::size_t i = 0; i < rings.size(); ++i)
    for (std::size_t k = 0; k < rings[i].size(); ++k) {
      const std::uint32_t f = face[first[i] + k];
      if (length[f]++ == 0) start[f] = {std::uint32_t(i), rings[i][k]};
    }
  std::size_t chords = 0;
  std::vector<std::uint32_t> walk;
  for (std::size_t f = 0; f < faces; ++f) {
    if (length[f] <= 3) continue;
    if ((f & 0xfff) == 0) check_interrupt(interrupter, 45.0);
    walk.clear();
    std::uint32_t from = start[f].first, to = start[f].second;
    for (std::uint32_t s = 0; s < length[f]; ++s) {
      walk.push_back(from);
      const std::size_t m = rings[to].size();
      const std::uint32_t next = rings[to][(slot(rings, to, from) + m - 1) % m];
      from = to, to = next;
    }
    while (walk.size() > 3) {
      const std::size_t k = walk.size();
      std::size_t best = k;
      std::pair<bool, double> best_key{true, 0.0};
      for (std::size_t i = 0; i < k; ++i) {
        const std::uint32_t a = walk[(i + k - 1) % k], b = walk[i], c = walk[(i + 1) % k];
        if (a == c || adjacent(rings, a, c)) continue;
        const bool across = folded_ear(positions, normals, a, b, c);
        const std::pair<bool, double> key{across, glm::length(positions[a] - positions[c])};
        if (best == k || key < best_key) best = i, best_key = key;
      }
      if (best == k) break;
      // Ear (p2 -> a -> b -> c -> c2): the chord a-c goes before p2 in a's ring and before b in c's.
      const std::uint32_t p2 = walk[(best + k - 2) % k], a = walk[(best + k - 1) % k], b = walk[best],
                          c = walk[(best + 1) % k];
      rings[a].insert(rings[a].begin() + std::ptrdiff_t(slot(rings, a, p2)), c);
      rings[c].insert(rings[c].begin() + std::ptrdiff_t(slot(rings, c, b)), a);
      walk.erase(walk.begin() + std::ptrdiff_t(best));
      ++chords;
    }
  }
  return chords;
}

constexpr double kMinCotangentWeight = 0.01, kMaxCotangentWeight = 1e6;

/// Step 9: mean value weights w_j = (tan(a_{j-1} / 2) + tan(a_j / 2)) / l_ij, a_j the angle at i
/// between ring members j and j + 1, and cotangent weights (cot of the two angles facing the
/// edge) / 2, both from the intrinsic triangles' side lengths.
SurfelGraph weighted(const Rings& rings, const EdgeLengths& lengths) {
  SurfelGraph g;
  std::vector<double> w, c;
  for (std::size_t i = 0; i < rings.size(); ++i) {
    const auto& ring = rings[i];
    const std::size_t m = ring.size();
    const auto self = std::uint32_t(i);
    auto half_tan = [&](std::uint32_t p, std::uint32_t q) { // of the angle a at i, from cot a
      const double cot = cotangent_facing(lengths(p, q), lengths(self, p), lengths(self, q));
      const double csc = std::sqrt(1.0 + cot * cot);
      return cot >= 0.0 ? 1.0 / (cot + csc) : csc - cot; // = csc a - cot a, without cancellation
    };
    w.assign(m, 0.0);
    double total = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const double len = std::max(lengths(self, ring[k]), 1e-300);
      w[k] = m >= 3 ? (half_tan(ring[(k + m - 1) % m], ring[k]) + half_tan(ring[k], ring[(k + 1) % m])) / len : 1.0 / len;
      if (!(w[k] > 0.0) || !std::isfinite(w[k])) w[k] = 1.0 / len;
      total += w[k];
    }
    c.assign(m, 0.0);
    double c_total = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t j = ring[k];
      auto cot_at = [&](std::uint32_t apex) {
        return cotangent_facing(lengths(self, j), lengths(self, apex), lengths(j, apex));
      };
      c[k] = 0.5 * (cot_at(ring[(k + m - 1) % m]) + cot_at(ring[(k + 1) % m]));
      // Raised where negative (a flip skipped for a double edge) or NaN, capped where a
      // triangle is degenerate.
      c[k] = c[k] > kMinCotangentWeight ? std::min(c[k], kMaxCotangentWeight) : kMinCotangentWeight;
      c_total += c[k];
    }
    for (std::size_t k = 0; k < m; ++k) {
      g.members.push_back(ring[k]);
      g.weights.push_back(w[k] / total);
      g.cotangent_weights.push_back(c[k] / c_total);
      g.lengths.push_back(lengths(self, ring[k]));
    }
    g.offsets.push_back(std::uint32_t(g.members.size()));
  }
  return g;
}

} // namespace

SurfelGraph planar_surfel_graph(const SurfaceFans& fans, const std::vector<Vec3>& positions,
                                const std::vector<Vec3>& normals, Interrupter* interrupter, SurfelGraphStats& stats) {
  Rings rings = non_crossing_edges(fans, positions, normals, interrupter, stats);
  sort_rings(rings, positions, normals);
  untwist(rings, positions, interrupter, stats);
  reorder_pinched_rings(rings, positions, normals, interrupter, stats);
  untwist(rings, positions, interrupter, stats);
  stats.polygons = face_polygons(rings, positions);
  stats.handle_cuts = HandleCutter(rings, interrupter).run(stats.cut_edges, stats.cut_lengths);
  stats.chords = triangulate_faces(rings, positions, normals, interrupter);
  std::vector<std::size_t> first;
  std::vector<std::uint32_t> face;
  stats.faces = label_faces(rings, first, face);
  stats.normal_flips = fit_edges_to_normals(rings, positions, normals, interrupter);
  EdgeLengths lengths(positions);
  stats.delaunay_flips = intrinsic_delaunay_flips(rings, lengths, interrupter);
  SurfelGraph g = weighted(rings, lengths);
  stats.edges = g.members.size() / 2;
  return g;
}

} // namespace levelset::surfelgraph
