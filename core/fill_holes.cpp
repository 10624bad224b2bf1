// Hole filling (Liepa 2003): triangulate each simple boundary loop by dynamic
// programming, refine the patch to its rim's density with Delaunay-style edge flips,
// then fair the new vertices with a uniform bi-Laplacian.
#include "core/fill_holes.h"

#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "core/edge_sides.h"
#include "core/error.h"
#include "core/union_find.h"

namespace meshrig {

const char* to_string(HoleOutcome outcome) {
  switch (outcome) {
    case HoleOutcome::filled:
      return "filled";
    case HoleOutcome::too_large:
      return "too_large";
    case HoleOutcome::not_simple:
      return "not_simple";
    case HoleOutcome::no_triangulation:
      return "no_triangulation";
  }
  return "filled";
}

void validate(const FillHolesOptions& o) {
  if (o.max_hole_edges < 3 || o.max_hole_edges > kMaxHoleEdges)
    throw Error(ErrorCode::invalid_options, "fill_holes (max hole edges) must be in 3.." +
                                                std::to_string(kMaxHoleEdges) + ", got " +
                                                std::to_string(o.max_hole_edges));
  if (!(o.density == 0 || (o.density >= 1 && o.density <= 10)))
    throw Error(ErrorCode::invalid_options, "fill_holes density must be 0 or in 1..10");
}

namespace {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<int, 3>;

// Unit normal of (a, b, c) (counterclockwise), or zero when degenerate.
Vec3 unit_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 n = (b - a).cross(c - a);
  const double l = n.norm();
  return l > 0 && std::isfinite(l) ? Vec3(n / l) : Vec3::Zero();
}

// The bend between two faces' unit normals: 0 flat, 2 folded back; 2 when either is degenerate.
double bend(const Vec3& a, const Vec3& b) {
  if (a.isZero() || b.isZero()) return 2.0;
  return 1.0 - a.dot(b);
}

// The mesh around the holes: its edges as sorted neighbour lists.
struct Neighbours {
  std::vector<int> start, list;
  explicit Neighbours(std::size_t nv) : start(nv + 1, 0) {}
  bool has(int a, int b) const {
    return std::binary_search(list.begin() + start[a], list.begin() + start[a + 1], b);
  }
};

// Liepa's triangulation of the loop P[0..n): the triangulation of least largest bend
// (between its triangles and with the rim faces RN[k] across edge k -> k+1), then of
// least area. An edge between two loop vertices that the mesh already has is not used.
// Returns triangles of loop indices, or nothing when every triangulation needs such an edge.
// `tick` is called between rows of the table (it may throw to cancel).
template <class HasEdge, class Tick>
std::vector<Tri> triangulate_loop(const std::vector<Vec3>& P, const std::vector<Vec3>& RN,
                                  HasEdge has_edge, Tick tick) {
  const int n = static_cast<int>(P.size());
  const double inf = std::numeric_limits<double>::infinity();
  const auto at = [n](int i, int j) { return static_cast<std::size_t>(i) * n + j; };
  std::vector<double> bend_of(static_cast<std::size_t>(n) * n, inf), area_of(bend_of.size(), 0);
  std::vector<int> split(bend_of.size(), -1);
  std::vector<Vec3> normal_of(bend_of.size(), Vec3::Zero());  // the triangle on edge (i, j)
  for (int i = 0; i + 1 < n; ++i) {
    bend_of[at(i, i + 1)] = 0;
    normal_of[at(i, i + 1)] = RN[i];
  }
  for (int len = 2; len < n; ++len) {
    if (len % 16 == 0) tick();
    for (int i = 0, j = len; j < n; ++i, ++j) {
      if (len < n - 1 && has_edge(i, j)) continue;
      double best_bend = inf, best_area = inf;
      int best = -1;
      Vec3 best_normal = Vec3::Zero();
      for (int m = i + 1; m < j; ++m) {
        const double b1 = bend_of[at(i, m)], b2 = bend_of[at(m, j)];
        if (b1 == inf || b2 == inf) continue;
        const Vec3 c = (P[m] - P[i]).cross(P[j] - P[i]);
        const double l = c.norm();
        const Vec3 t = l > 0 ? Vec3(c / l) : Vec3::Zero();
        double b = std::max({b1, b2, bend(t, normal_of[at(i, m)]), bend(t, normal_of[at(m, j)])});
        if (len == n - 1) b = std::max(b, bend(t, RN[n - 1]));
        const double a = area_of[at(i, m)] + area_of[at(m, j)] + 0.5 * l;
        if (b < best_bend || (b == best_bend && a < best_area)) {
          best_bend = b;
          best_area = a;
          best = m;
          best_normal = t;
        }
      }
      if (best < 0) continue;
      bend_of[at(i, j)] = best_bend;
      area_of[at(i, j)] = best_area;
      split[at(i, j)] = best;
      normal_of[at(i, j)] = best_normal;
    }
  }
  std::vector<Tri> tris;
  if (bend_of[at(0, n - 1)] == inf) return tris;
  std::vector<std::pair<int, int>> todo{{0, n - 1}};
  while (!todo.empty()) {
    auto [i, j] = todo.back();
    todo.pop_back();
    const int m = split[at(i, j)];
    tris.push_back({i, m, j});
    if (m - i >= 2) todo.emplace_back(i, m);
    if (j - m >= 2) todo.emplace_back(m, j);
  }
  std::sort(tris.begin(), tris.end());
  return tris;
}

// A hole's patch: vertices 0..n-1 are the loop's (mesh vertices), the rest are new.
class Patch {
 public:
  // rim_normals[k]: the unit normal of the mesh face across rim edge k -> k + 1.
  Patch(std::vector<Vec3> pos, std::vector<double> scale, std::vector<Tri> faces,
        std::vector<Vec3> rim_normals)
      : pos_(std::move(pos)),
        scale_(std::move(scale)),
        faces_(std::move(faces)),
        rim_normals_(std::move(rim_normals)),
        rim_(static_cast<int>(pos_.size())) {
    for (int f = 0; f < static_cast<int>(faces_.size()); ++f)
      for (int k = 0; k < 3; ++k) half_[{faces_[f][k], faces_[f][(k + 1) % 3]}] = f;
  }

  const std::vector<Vec3>& positions() const { return pos_; }
  std::vector<Vec3>& positions() { return pos_; }
  const std::vector<Tri>& faces() const { return faces_; }
  int rim() const { return rim_; }

  // Splits every triangle whose centroid is far from its corners relative to the local
  // edge scale (Liepa's density test), then flips edges towards Delaunay; repeats.
  template <class HasRimEdge, class Tick>
  void refine(double density, std::size_t max_vertices, HasRimEdge has_rim_edge, Tick tick) {
    for (int pass = 0; pass < 64; ++pass) {
      tick();
      bool split_any = false;
      const int nf = static_cast<int>(faces_.size());
      for (int f = 0; f < nf && pos_.size() < max_vertices; ++f) {
        const Tri t = faces_[f];
        const Vec3 c = (pos_[t[0]] + pos_[t[1]] + pos_[t[2]]) / 3.0;
        const double s = (scale_[t[0]] + scale_[t[1]] + scale_[t[2]]) / 3.0;
        bool far = true;
        for (int k = 0; k < 3 && far; ++k) {
          const double d = density * (c - pos_[t[k]]).norm();
          far = d > s && d > scale_[t[k]];
        }
        if (!far) continue;
        split_face(f, c, s);
        split_any = true;
      }
      relax(has_rim_edge);
      if (!split_any) break;
    }
  }

  // Flips interior edges whose opposite angles sum to more than pi, until none is left.
  template <class HasRimEdge>
  void relax(HasRimEdge has_rim_edge) {
    const double pi = 3.14159265358979323846;
    for (int pass = 0; pass < 100; ++pass) {
      std::vector<std::pair<int, int>> edges;
      for (const auto& [e, f] : half_)
        if (e.first < e.second && half_.count({e.second, e.first})) edges.push_back(e);
      bool flipped = false;
      for (const auto& [a, b] : edges) {
        auto i1 = half_.find({a, b}), i2 = half_.find({b, a});
        if (i1 == half_.end() || i2 == half_.end()) continue;  // flipped away this pass
        const int f1 = i1->second, f2 = i2->second;
        const int c = opposite(f1, a, b), d = opposite(f2, b, a);
        if (c == d || half_.count({c, d}) || half_.count({d, c})) continue;
        if (c < rim_ && d < rim_ && has_rim_edge(c, d)) continue;
        if (angle(a, c, b) + angle(b, d, a) <= pi + 1e-9) continue;
        // The flip must not fold the quad or its neighbours over (a bend past 90 degrees)
        // unless they already were.
        const Vec3 o1 = unit_normal(pos_[a], pos_[b], pos_[c]);
        const Vec3 o2 = unit_normal(pos_[b], pos_[a], pos_[d]);
        const Vec3 n1 = unit_normal(pos_[a], pos_[d], pos_[c]);
        const Vec3 n2 = unit_normal(pos_[d], pos_[b], pos_[c]);
        const double before =
            std::max({bend(o1, o2), bend(o2, across(a, d, f2)), bend(o2, across(d, b, f2)),
                      bend(o1, across(b, c, f1)), bend(o1, across(c, a, f1))});
        const double after =
            std::max({bend(n1, n2), bend(n1, across(a, d, f2)), bend(n2, across(d, b, f2)),
                      bend(n2, across(b, c, f1)), bend(n1, across(c, a, f1))});
        if (after > std::max(before, kFlipBend)) continue;
        half_.erase({a, b});
        half_.erase({b, a});
        faces_[f1] = {a, d, c};
        faces_[f2] = {d, b, c};
        half_[{a, d}] = f1;
        half_[{d, c}] = f1;
        half_[{c, a}] = f1;
        half_[{d, b}] = f2;
        half_[{b, c}] = f2;
        half_[{c, d}] = f2;
        flipped = true;
      }
      if (!flipped) break;
    }
  }

  // The smallest cosine between the normals of two patch triangles sharing an edge
  // (-1 if a triangle is degenerate); <= 0 means the patch folds over.
  double min_cosine() const {
    std::vector<Vec3> n(faces_.size());
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      n[f] = unit_normal(pos_[faces_[f][0]], pos_[faces_[f][1]], pos_[faces_[f][2]]);
      if (n[f].isZero()) return -1;
    }
    double worst = 1;
    for (const auto& [e, f] : half_) {
      auto o = half_.find({e.second, e.first});
      if (o != half_.end()) worst = std::min(worst, n[f].dot(n[o->second]));
    }
    return worst;
  }

  // Sorted neighbours of each patch vertex, over patch edges.
  std::vector<std::vector<int>> neighbours() const {
    std::vector<std::vector<int>> nb(pos_.size());
    for (const auto& [e, f] : half_) {
      nb[e.first].push_back(e.second);
      nb[e.second].push_back(e.first);
    }
    for (auto& l : nb) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
    return nb;
  }

 private:
  static constexpr double kFlipBend = 1.0;  // 1 - cos(90°)

  // The unit normal of the face across edge u -> v (of patch face `self`): a patch face,
  // or the mesh face across a rim edge; zero if there is none.
  Vec3 across(int u, int v, int self) const {
    auto it = half_.find({v, u});
    if (it != half_.end() && it->second != self)
      return unit_normal(pos_[faces_[it->second][0]], pos_[faces_[it->second][1]],
                         pos_[faces_[it->second][2]]);
    if (u < rim_ && v < rim_ && v == (u + 1) % rim_) return rim_normals_[u];
    return Vec3::Zero();
  }

  int opposite(int f, int a, int b) const {
    for (int v : faces_[f])
      if (v != a && v != b) return v;
    return a;
  }
  // The angle at corner v of triangle (a, v, b).
  double angle(int a, int v, int b) const {
    const Vec3 u = pos_[a] - pos_[v], w = pos_[b] - pos_[v];
    return std::atan2(u.cross(w).norm(), u.dot(w));
  }
  void split_face(int f, const Vec3& c, double s) {
    const int x = static_cast<int>(pos_.size());
    pos_.push_back(c);
    scale_.push_back(s);
    const auto [a, b, d] = faces_[f];
    const int f2 = static_cast<int>(faces_.size()), f3 = f2 + 1;
    faces_[f] = {a, b, x};
    faces_.push_back({b, d, x});
    faces_.push_back({d, a, x});
    half_[{a, b}] = f;
    half_[{b, x}] = f;
    half_[{x, a}] = f;
    half_[{b, d}] = f2;
    half_[{d, x}] = f2;
    half_[{x, b}] = f2;
    half_[{d, a}] = f3;
    half_[{a, x}] = f3;
    half_[{x, d}] = f3;
  }

  std::vector<Vec3> pos_;
  std::vector<double> scale_;
  std::vector<Tri> faces_;
  std::vector<Vec3> rim_normals_;
  int rim_;
  std::map<std::pair<int, int>, int> half_;  // directed edge -> its face
};

}  // namespace

FillHolesReport fill_holes(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Eigen::MatrixXd& FV,
                           Eigen::MatrixXi& FF, const FillHolesOptions& options,
                           const Progress& progress) {
  validate(options);
  progress.report("fill_holes", 0.0);
  const int nv = static_cast<int>(V.rows());
  const int nf = static_cast<int>(F.rows());
  if (V.cols() != 3 || F.cols() != 3 || (nf > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= nv)))
    throw Error(ErrorCode::internal, "fill_holes: V must be #V by 3 and F #F by 3 over V");
  FillHolesReport report;

  std::vector<std::int32_t> ids(3 * static_cast<std::size_t>(nf));
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ids[3 * f + k] = F(f, k);
  const std::vector<intake::Side> sides = intake::sorted_sides(ids, static_cast<std::size_t>(nv));

  // Edges as neighbour lists; boundary edges as hole half-edges (against their face's
  // direction), each with the face it borders.
  Neighbours nb(static_cast<std::size_t>(nv));
  struct Half {
    int from, to, face;
  };
  std::vector<Half> halves;
  for (std::size_t s = 0, e; s < sides.size(); s = e) {
    for (e = s + 1; e < sides.size() && sides[e].lo == sides[s].lo && sides[e].hi == sides[s].hi;)
      ++e;
    ++nb.start[sides[s].lo + 1];
    ++nb.start[sides[s].hi + 1];
    if (e - s != 1) continue;
    const intake::Side& d = sides[s];
    const bool forward = d.c_hi == d.c_lo - d.c_lo % 3 + (d.c_lo % 3 + 1) % 3;
    halves.push_back(forward ? Half{d.hi, d.lo, d.c_lo / 3} : Half{d.lo, d.hi, d.c_lo / 3});
  }
  for (int v = 0; v < nv; ++v) nb.start[v + 1] += nb.start[v];
  nb.list.resize(nb.start[nv]);
  {
    std::vector<int> fill(nb.start.begin(), nb.start.end() - 1);
    for (std::size_t s = 0, e; s < sides.size(); s = e) {
      for (e = s + 1; e < sides.size() && sides[e].lo == sides[s].lo && sides[e].hi == sides[s].hi;)
        ++e;
      nb.list[fill[sides[s].lo]++] = sides[s].hi;
      nb.list[fill[sides[s].hi]++] = sides[s].lo;
    }
    for (int v = 0; v < nv; ++v)
      std::sort(nb.list.begin() + nb.start[v], nb.list.begin() + nb.start[v + 1]);
  }

  auto position = [&](int v) { return Vec3(V(v, 0), V(v, 1), V(v, 2)); };
  auto face_normal = [&](int f) {
    return unit_normal(position(F(f, 0)), position(F(f, 1)), position(F(f, 2)));
  };
  const auto key = [nv](int a, int b) {
    return static_cast<std::uint64_t>(a) * static_cast<std::uint64_t>(nv) +
           static_cast<std::uint64_t>(b);
  };

  // Boundary pieces (connected boundary edges), named by their smallest vertex.
  UnionFind uf(static_cast<std::size_t>(nv));
  std::vector<int> out_count(nv, 0), out_half(nv, -1);
  std::vector<std::pair<std::uint64_t, int>> half_of;  // (from, to) -> hole half-edge
  for (std::size_t h = 0; h < halves.size(); ++h) {
    uf.unite(halves[h].from, halves[h].to);
    ++out_count[halves[h].from];
    out_half[halves[h].from] = static_cast<int>(h);
    half_of.emplace_back(key(halves[h].from, halves[h].to), static_cast<int>(h));
  }
  std::sort(half_of.begin(), half_of.end());
  // Every face side as a directed edge -> its face, for turning around a vertex.
  std::vector<std::pair<std::uint64_t, int>> face_of;
  if (!halves.empty())
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) face_of.emplace_back(key(F(f, k), F(f, (k + 1) % 3)), f);
  std::sort(face_of.begin(), face_of.end());
  auto find_unique = [](const std::vector<std::pair<std::uint64_t, int>>& v, std::uint64_t k) {
    auto it = std::lower_bound(v.begin(), v.end(), std::make_pair(k, INT32_MIN));
    if (it == v.end() || it->first != k) return -1;
    if (it + 1 != v.end() && (it + 1)->first == k) return -2;  // repeated: inconsistent
    return it->second;
  };
  // The hole half-edge after h = (u -> v): the one out of v; where holes touch at v, one
  // that bounds the same gap between v's fans of faces as h. Turning around v through the
  // faces from h's face reaches the far end of h's own fan, whose hole half-edge bounds
  // another gap; so the next is one of the others, the one making the smallest angle with
  // v -> u (the only one when two holes touch). -1 if the faces at v are not consistently
  // oriented fans.
  auto next_half = [&](int h) {
    const int u = halves[h].from, v = halves[h].to;
    if (out_count[v] == 1) return out_half[v];
    int f = halves[h].face, same = -1;
    const int steps = nb.start[v + 1] - nb.start[v] + 2;
    for (int s = 0; s < steps && same < 0; ++s) {
      int k = 0;
      while (k < 3 && F(f, k) != v) ++k;
      if (k == 3) return -1;
      const int w = F(f, (k + 2) % 3);  // f enters v from w
      const int g = find_unique(face_of, key(v, w));
      if (g == -2) return -1;
      if (g == -1) {
        same = find_unique(half_of, key(v, w));
        if (same < 0) return -1;
      }
      f = g;
    }
    if (same < 0) return -1;
    int best = -1;
    double best_cos = -2;
    const Vec3 back = (position(u) - position(v)).normalized();
    auto it =
        std::lower_bound(half_of.begin(), half_of.end(), std::make_pair(key(v, 0), INT32_MIN));
    for (; it != half_of.end() && halves[it->second].from == v; ++it) {
      if (it->second == same) continue;
      const double c = back.dot((position(halves[it->second].to) - position(v)).normalized());
      if (c > best_cos) best_cos = c, best = it->second;
    }
    return best;
  };

  // Holes: the loops of hole half-edges; a piece where a loop cannot be followed is one
  // not_simple hole.
  struct Hole {
    HoleInfo info;
    std::vector<int> loop;  // vertices, from the smallest
    std::vector<Vec3> rim_normals;
  };
  std::map<int, std::vector<int>> pieces;  // root -> its half-edges
  for (std::size_t h = 0; h < halves.size(); ++h)
    pieces[uf.find(halves[h].from)].push_back(static_cast<int>(h));
  std::vector<Hole> holes;
  std::vector<char> seen(halves.size(), 0);
  for (const auto& [root, hs] : pieces) {
    std::vector<Hole> loops;
    bool ok = true;
    for (int h0 : hs) {
      if (seen[h0]) continue;
      Hole hole;
      int h = h0;
      do {
        seen[h] = 1;
        hole.loop.push_back(halves[h].from);
        hole.rim_normals.push_back(face_normal(halves[h].face));
        h = next_half(h);
      } while (h >= 0 && !seen[h] && hole.loop.size() <= hs.size());
      if (h != h0) {
        ok = false;
        break;
      }
      std::vector<int> sorted = hole.loop;
      std::sort(sorted.begin(), sorted.end());
      const auto first = std::min_element(hole.loop.begin(), hole.loop.end());
      const auto shift = first - hole.loop.begin();
      std::rotate(hole.loop.begin(), first, hole.loop.end());
      std::rotate(hole.rim_normals.begin(), hole.rim_normals.begin() + shift,
                  hole.rim_normals.end());
      hole.info.edges = hole.loop.size();
      hole.info.smallest_vertex = hole.loop[0];
      if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end() || sorted.size() < 3)
        hole.info.outcome = HoleOutcome::not_simple;  // through one vertex twice
      loops.push_back(std::move(hole));
    }
    if (!ok) {
      Hole piece;
      piece.info.edges = hs.size();
      piece.info.smallest_vertex = root;
      piece.info.outcome = HoleOutcome::not_simple;
      loops.assign(1, std::move(piece));
      for (int h : hs) seen[h] = 1;
    }
    std::stable_sort(loops.begin(), loops.end(), [](const Hole& a, const Hole& b) {
      return a.info.smallest_vertex < b.info.smallest_vertex;
    });
    for (Hole& l : loops) holes.push_back(std::move(l));
  }

  std::set<std::pair<int, int>> added_edges;  // rim-to-rim edges of the patches so far
  std::vector<Vec3> new_vertices;
  std::vector<Tri> new_faces;
  std::size_t total_edges = 0, done_edges = 0;
  for (const Hole& hole : holes) total_edges += hole.info.edges;
  for (Hole& hole : holes) {
    const double done = total_edges ? double(done_edges) / double(total_edges) : 1.0;
    auto tick = [&] { progress.report("fill_holes", done); };
    tick();
    done_edges += hole.info.edges;
    HoleInfo& info = hole.info;
    const std::vector<int>& loop = hole.loop;
    const std::vector<Vec3>& rim_normals = hole.rim_normals;
    if (info.outcome == HoleOutcome::not_simple) {
      // left open
    } else if (static_cast<int>(info.edges) > options.max_hole_edges) {
      info.outcome = HoleOutcome::too_large;
    } else {
      const int n = static_cast<int>(loop.size());
      std::vector<Vec3> P(n);
      std::vector<double> scale(n, 0);
      for (int i = 0; i < n; ++i) {
        P[i] = position(loop[i]);
        const int v = loop[i], deg = nb.start[v + 1] - nb.start[v];
        for (int k = nb.start[v]; k < nb.start[v + 1]; ++k)
          scale[i] += (position(nb.list[k]) - P[i]).norm();
        if (deg > 0) scale[i] /= deg;
      }
      auto has_rim_edge = [&](int i, int j) {
        const int a = loop[i], b = loop[j];
        return a == b || nb.has(a, b) || added_edges.count({std::min(a, b), std::max(a, b)}) > 0;
      };
      std::vector<Tri> tris = triangulate_loop(P, rim_normals, has_rim_edge, tick);
      if (tris.empty()) {
        info.outcome = HoleOutcome::no_triangulation;
      } else {
        Patch patch(P, scale, std::move(tris), rim_normals);
        if (options.density > 0)
          patch.refine(options.density, 100 * static_cast<std::size_t>(n) * n, has_rim_edge, tick);
        const int base = nv + static_cast<int>(new_vertices.size());
        auto global = [&](int local) { return local < n ? loop[local] : base + local - n; };
        const int added = static_cast<int>(patch.positions().size()) - n;
        if (options.fair && added > 0) {
          // Uniform bi-Laplacian L(L(x)) = 0 at every new vertex; the rim and the rim's
          // mesh neighbours are fixed.
          const std::vector<std::vector<int>> pnb = patch.neighbours();
          std::map<int, std::vector<int>> rim_nb;  // rim vertex (global) -> all neighbours
          for (int i = 0; i < n; ++i) {
            std::vector<int> l(nb.list.begin() + nb.start[loop[i]],
                               nb.list.begin() + nb.start[loop[i] + 1]);
            for (int j : pnb[i]) l.push_back(global(j));
            std::sort(l.begin(), l.end());
            l.erase(std::unique(l.begin(), l.end()), l.end());
            rim_nb[loop[i]] = std::move(l);
          }
          auto neighbours_of = [&](int g) -> std::vector<int> {
            if (g >= base) {
              std::vector<int> l;
              for (int j : pnb[g - base + n]) l.push_back(global(j));
              return l;
            }
            return rim_nb.at(g);
          };
          auto known = [&](int g) { return g < base ? position(g) : Vec3::Zero(); };
          std::vector<Eigen::Triplet<double>> trip;
          Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(added, 3);
          for (int u = 0; u < added; ++u) {
            const int gu = base + u;
            std::map<int, double> row;
            auto add_laplacian = [&](int g, double w) {  // w * L(g)
              const std::vector<int> l = neighbours_of(g);
              for (int k : l) row[k] += w / static_cast<double>(l.size());
              row[g] -= w;
            };
            const std::vector<int> lu = neighbours_of(gu);
            for (int j : lu) add_laplacian(j, 1.0 / static_cast<double>(lu.size()));
            add_laplacian(gu, -1.0);
            for (const auto& [g, w] : row) {
              if (g >= base)
                trip.emplace_back(u, g - base, w);
              else
                rhs.row(u) -= w * known(g).transpose();
            }
          }
          Eigen::SparseMatrix<double> A(added, added);
          A.setFromTriplets(trip.begin(), trip.end());
          Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
          tick();
          lu.compute(A);
          if (lu.info() == Eigen::Success) {
            const Eigen::MatrixXd X = lu.solve(rhs);
            if (lu.info() == Eigen::Success && X.allFinite()) {
              // The largest step towards the faired positions (1, 1/2, ... 1/64) that folds
              // nothing; if every step folds and so does the unfaired patch, the least folded.
              const std::vector<Vec3> before = patch.positions();
              auto place = [&](double t) {
                for (int u = 0; u < added; ++u)
                  patch.positions()[n + u] =
                      before[n + u] + t * (X.row(u).transpose() - before[n + u]);
              };
              double best_t = 0, best_cos = patch.min_cosine();
              for (double t = 1; t > 0.01; t *= 0.5) {
                place(t);
                const double c = patch.min_cosine();
                if (c > 0 || (best_cos <= 0 && c > best_cos)) best_t = t, best_cos = c;
                if (c > 0) break;
              }
              place(best_t);
            }
          }
        }
        for (int u = n; u < static_cast<int>(patch.positions().size()); ++u)
          new_vertices.push_back(patch.positions()[u]);
        for (const Tri& t : patch.faces()) {
          new_faces.push_back({global(t[0]), global(t[1]), global(t[2])});
          for (int k = 0; k < 3; ++k)
            if (t[k] < n && t[(k + 1) % 3] < n)
              added_edges.insert({std::min(loop[t[k]], loop[t[(k + 1) % 3]]),
                                  std::max(loop[t[k]], loop[t[(k + 1) % 3]])});
        }
        info.vertices_added = static_cast<std::size_t>(added);
        info.faces_added = patch.faces().size();
      }
    }
    if (info.outcome == HoleOutcome::filled) {
      ++report.holes_filled;
      report.edges_filled += info.edges;
      report.vertices_added += info.vertices_added;
      report.faces_added += info.faces_added;
    } else {
      ++report.holes_left;
      report.edges_left += info.edges;
    }
    report.holes.push_back(info);
  }

  progress.report("fill_holes", 1.0);
  FV.resize(nv + static_cast<Eigen::Index>(new_vertices.size()), 3);
  FV.topRows(nv) = V;
  for (std::size_t i = 0; i < new_vertices.size(); ++i)
    FV.row(nv + static_cast<Eigen::Index>(i)) = new_vertices[i].transpose();
  FF.resize(nf + static_cast<Eigen::Index>(new_faces.size()), 3);
  FF.topRows(nf) = F;
  for (std::size_t i = 0; i < new_faces.size(); ++i)
    for (int k = 0; k < 3; ++k) FF(nf + static_cast<Eigen::Index>(i), k) = new_faces[i][k];
  return report;
}

FillHolesReport fill_holes(Mesh& mesh, const FillHolesOptions& options, const Progress& progress) {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;
  FillHolesReport r = fill_holes(mesh.V, mesh.F, V, F, options, progress);
  mesh.V = std::move(V);
  mesh.F = std::move(F);
  mesh.holes_filled += r.holes_filled;
  mesh.hole_edges_filled += r.edges_filled;
  return r;
}

}  // namespace meshrig
